// SPDX-License-Identifier: MIT
// Measure's session: "a reading at least this accurate" from a part at rest, fed
// with an ideal part's samples (gravity at a known pitch plus Gaussian noise), so
// every angle is checked against the truth with a tolerance from the noise alone.
// The bounds asked for are taken from a reference pipeline only where the test is
// about the order of things (a longer mean is more accurate), never as the truth.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "bus_errors.hpp"
#include "measure_session.hpp"
#include "tilt/pipeline.hpp"
#include "tilt1_api.hpp"

using namespace tiltd;
using namespace std::chrono;

namespace {

constexpr double rate_hz = 1000.0;
constexpr double noise_g = 0.004; // the part's specified 4 mg rms

// An ideal part at `pitch_deg` (roll 0) sampled at 1 kHz with 4 mg of noise.
struct still_part {
	double pitch_deg = 5.0;
	double yaw_dps = 0.0;
	std::mt19937_64 rng{2024};
	std::normal_distribution<double> noise{0.0, noise_g};
	std::uint64_t i = 0;

	tilt::sample next()
	{
		const double t = pitch_deg * std::numbers::pi / 180.0;
		tilt::sample s;
		s.time = microseconds(1000 * i++);
		s.accel = {tilt::g_force(std::sin(t) + noise(rng)), tilt::g_force(noise(rng)),
			   tilt::g_force(std::cos(t) + noise(rng))};
		s.yaw_rate = tilt::deg_per_s(yaw_dps);
		s.temperature = tilt::celsius(25.0);
		return s;
	}
};

measure_request request(double accuracy, seconds timeout, seconds motion_limit = seconds(10))
{
	return parse_measure_request(accuracy, static_cast<std::uint32_t>(timeout.count()),
				     static_cast<double>(motion_limit.count()));
}

// The ideal part's coefficients with every step the planner has, temperature
// points around the 25 °C it is read at: what is left of the Accuracy is the
// uncalibratable offset term and the noise of the mean, so a longer mean shows.
tilt::calibration full_calibration()
{
	tilt::calibration c;
	c.model = "adxc1501";
	c.steps = tilt::step_six_position | tilt::step_temp_offset | tilt::step_temp_gain |
		  tilt::step_linearity;
	c.temperature_points = {tilt::celsius(-40.0), tilt::celsius(25.0), tilt::celsius(85.0)};
	return c;
}

// The Accuracy a running mean of n samples of this part shows.
double accuracy_after(std::size_t n)
{
	tilt::pipeline_config c;
	c.average_n = n;
	tilt::pipeline p(c, full_calibration());
	still_part part;
	for (std::size_t k = 0; k < n; ++k)
		p.push(part.next());
	const auto r = p.current_reading();
	EXPECT_TRUE(r.valid && r.stationary);
	return r.accuracy.value();
}

// Feeds `part` to `s` in batches of 50 samples (like tiltd's wakeups), judging
// after each, on the samples' clock; stops when it ended or after `max` samples.
measure_state run(measure_session &s, still_part &part, std::size_t max)
{
	for (std::size_t k = 0; k < max; k += 50) {
		tilt::sample last;
		for (int j = 0; j < 50; ++j)
			s.push(last = part.next());
		if (s.update(last.time) != measure_state::running)
			break;
	}
	return s.state();
}

} // namespace

TEST(TiltdMeasure, AveragesLongerUntilTheBoundIsMet)
{
	// A mean of 3000 samples is more accurate than one of 100 (the noise term):
	// asking for what 3000 give makes the session average well past its minimum.
	const double bound = accuracy_after(3000);
	ASSERT_LT(bound, accuracy_after(measure_min_samples));
	still_part part;
	measure_session s({}, full_calibration(), rate_hz, request(bound, seconds(30)), 0ns);
	ASSERT_EQ(run(s, part, 30000), measure_state::reached) << s.failure();
	const auto &r = s.reading();
	EXPECT_LE(r.accuracy.value(), bound);
	EXPECT_GT(r.averaged, 1000u) << "a mean of the minimum 100 samples is not that accurate";
	// A bound the pipeline reuses (coverage_bound_cache) is that of a σ up to 4/3
	// of this mean's, so of a mean up to 16/9 as short: 3000 samples' bound is
	// shown by 5334 at the latest.
	EXPECT_LE(r.averaged, 5334u);
	EXPECT_TRUE(r.stationary);
	// An ideal part: the mean is off by its noise only, 4 mg / √1000 ≈ 0.13 mg
	// (0.007°); 0.05° is seven times that.
	EXPECT_NEAR(r.pitch.value(), 5.0, 0.05);
	EXPECT_NEAR(r.roll.value(), 0.0, 0.05);
	EXPECT_DOUBLE_EQ(r.temperature.value(), 25.0);
}

TEST(TiltdMeasure, ALooseBoundIsMetByTheMinimumMean)
{
	still_part part;
	measure_session s({}, {}, rate_hz, request(45.0, seconds(5)), 0ns);
	ASSERT_EQ(run(s, part, 5000), measure_state::reached);
	EXPECT_GE(s.reading().averaged, measure_min_samples);
	EXPECT_LE(s.reading().averaged, measure_min_samples + 50);
	EXPECT_NEAR(s.reading().pitch.value(), 5.0, 0.1) << "4 mg / √100: 0.4 mg, 0.02°";
}

TEST(TiltdMeasure, ABoundBelowWhatThePartCanReachIsNamedWithWhatItCan)
{
	still_part part;
	measure_session s({}, {}, rate_hz, request(0.001, seconds(30)), 0ns);
	ASSERT_EQ(run(s, part, 30000), measure_state::failed);
	ASSERT_NE(s.failure_error(), nullptr);
	EXPECT_STREQ(s.failure_error(), tilt1::error::accuracy_unreachable);
	// Refused as soon as the minimum mean is judged, not at the deadline.
	EXPECT_LT(s.reading().averaged, 200u);
	EXPECT_GT(s.reachable(), 0.001);
	EXPECT_LE(s.reachable(), s.reading().accuracy.value());
	EXPECT_NE(s.failure().find("can reach here: ±"), std::string::npos) << s.failure();
	EXPECT_NE(s.failure().find("uncalibrated"), std::string::npos) << s.failure();
}

TEST(TiltdMeasure, MotionThatNeverStopsFailsNotStationary)
{
	still_part part;
	part.yaw_dps = 30.0; // turning: the detector's 2 °/s is far exceeded
	measure_session s({}, {}, rate_hz, request(10.0, seconds(30), seconds(2)), 0ns);
	ASSERT_EQ(run(s, part, 30000), measure_state::failed);
	EXPECT_STREQ(s.failure_error(), tilt1::error::not_stationary);
	EXPECT_NE(s.failure().find("kept moving"), std::string::npos) << s.failure();
	// Sample time: 2 s of motion, judged every 50 ms, long before the 30 s.
	EXPECT_LE(part.i, 2200u);
}

TEST(TiltdMeasure, MotionRestartsTheMean)
{
	// Turning at 20° nose up for 0.5 s, then still at 5°: the reading holds only
	// the still samples.
	still_part part;
	part.pitch_deg = 20.0;
	part.yaw_dps = 30.0;
	measure_session s({}, {}, rate_hz, request(45.0, seconds(30)), 0ns);
	EXPECT_EQ(run(s, part, 500), measure_state::running);
	part.pitch_deg = 5.0;
	part.yaw_dps = 0.0;
	ASSERT_EQ(run(s, part, 5000), measure_state::reached);
	EXPECT_NEAR(s.reading().pitch.value(), 5.0, 0.1);
}

TEST(TiltdMeasure, TheDeadlineAtRestNamesTheBestReached)
{
	// What 3000 samples reach cannot be had from the 1000 one second gives.
	// (Beyond some 10⁴ samples the noise term no longer moves the bound: the
	// uniform terms dominate it, and a mean that differs by its noise moves the
	// bound as much as 10⁵ samples would.)
	const double bound = accuracy_after(3000);
	still_part part;
	measure_session s({}, full_calibration(), rate_hz, request(bound, seconds(1)), 0ns);
	EXPECT_EQ(s.window(), 1000u) << "the mean is as long as the timeout allows";
	EXPECT_EQ(run(s, part, 1000), measure_state::running);
	EXPECT_EQ(s.update(seconds(1)), measure_state::failed);
	EXPECT_STREQ(s.failure_error(), tilt1::error::measure_timed_out);
	EXPECT_NE(s.failure().find("not reached within 1 s"), std::string::npos) << s.failure();
	EXPECT_NE(s.failure().find("the best was ±"), std::string::npos) << s.failure();
}

TEST(TiltdMeasure, NoSamplesByTheDeadlineTimesOut)
{
	measure_session s({}, {}, rate_hz, request(1.0, seconds(2)), 0ns);
	EXPECT_EQ(s.update(seconds(1)), measure_state::running);
	EXPECT_EQ(s.update(seconds(2)), measure_state::failed);
	EXPECT_STREQ(s.failure_error(), tilt1::error::measure_timed_out);
	EXPECT_NE(s.failure().find("no samples arrived"), std::string::npos) << s.failure();
}

TEST(TiltdMeasure, TheMeanIsBoundedByTheLongestThePipelineKeeps)
{
	measure_session s({}, {}, rate_hz, request(1.0, seconds(3600)), 0ns);
	EXPECT_EQ(s.window(), tilt::max_average_n);
	measure_session unknown_rate({}, {}, 0.0, request(1.0, seconds(1)), 0ns);
	EXPECT_EQ(unknown_rate.window(), tilt::max_average_n);
}

TEST(TiltdMeasure, ArgumentsOutOfRangeAreInvalidArguments)
{
	auto refused = [](double accuracy, std::uint32_t timeout, const char *names) {
		try {
			(void)parse_measure_request(accuracy, timeout, 10.0);
		} catch (const bus_error &e) {
			EXPECT_STREQ(e.name(), tilt1::error::invalid_argument);
			EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
			return;
		}
		ADD_FAILURE() << accuracy << ", " << timeout << " accepted";
	};
	refused(std::nan(""), 10, "accuracy_deg");
	refused(0.0, 10, "accuracy_deg");
	refused(-1.0, 10, "accuracy_deg");
	refused(90.5, 10, "accuracy_deg");
	refused(HUGE_VAL, 10, "accuracy_deg");
	refused(1.0, 0, "timeout_s");
	refused(1.0, 3601, "timeout_s");
	const auto ok = parse_measure_request(0.5, 20, 3.0);
	EXPECT_EQ(ok.accuracy_deg, 0.5);
	EXPECT_EQ(ok.timeout, seconds(20));
	EXPECT_EQ(ok.motion_limit, seconds(3));
}
