// SPDX-License-Identifier: MIT
// The daemon's capture state machine, fed with simulated samples.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "capture_session.hpp"
#include "manager.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"
#include "tilt/part_model.hpp"
#include "tilt1_api.hpp"

using namespace tiltd;
using namespace std::chrono;

namespace {
tilt::sample at_rest(std::uint64_t i, double x = 0.0, double z = 1.0)
{
	tilt::sample s;
	s.time = milliseconds(i);
	s.accel = {tilt::g_force(x), tilt::g_force(0.0), tilt::g_force(z)};
	return s;
}
// A 3-axis part with a temperature sensor, as the backends report one.
tilt::sensor_info part(bool has_temperature = true)
{
	tilt::sensor_info i;
	i.model = "adxc1501";
	i.has_temperature = has_temperature;
	return i;
}

// Feeds `c` up to `n` samples of a part at rest reading (x, 0, z) g.
capture_step feed(capture_session &c, std::size_t n, double x, double z)
{
	capture_step st;
	for (std::uint64_t i = 0; i < n && !st.finished; ++i)
		st = c.push(at_rest(i, x, z), milliseconds(i));
	return st;
}
} // namespace

TEST(TiltdCapture, CompletesWithRateLimitedProgress)
{
	capture_session c(part(), tilt::parse_position("level"), 500, {}, seconds(10), milliseconds(100));
	std::size_t signals = 0;
	capture_step last;
	std::uint64_t i = 0;
	// 1 kHz samples, clock advancing with them: 0.5 s of capture.
	for (; i < 2000 && !last.finished; ++i) {
		last = c.push(at_rest(i), milliseconds(i));
		signals += last.progress_due;
	}
	ASSERT_TRUE(last.finished);
	EXPECT_EQ(c.state(), tilt::capture_state::done);
	EXPECT_TRUE(last.progress_due) << "the final progress always goes out";
	EXPECT_GE(signals, 5u);
	EXPECT_LE(signals, 7u) << "~10/s over 0.5 s";
	const auto r = c.result();
	EXPECT_EQ(r.samples, 500u);
	EXPECT_NEAR(r.mean[2].value(), 1.0, 1e-12);
	EXPECT_EQ(c.position_name(), "level");
	// After completion further samples change nothing.
	EXPECT_FALSE(c.push(at_rest(i), milliseconds(i)).progress_due);
}

TEST(TiltdCapture, MotionRestartsAndIsReportedAtOnce)
{
	capture_session c(part(), tilt::parse_position("+x"), 200, {}, seconds(10), seconds(100));
	std::uint64_t i = 0;
	EXPECT_TRUE(c.push(at_rest(i++, 1.0, 0.0), milliseconds(0)).progress_due);
	for (; i < 100; ++i)
		EXPECT_FALSE(c.push(at_rest(i, 1.0, 0.0), milliseconds(0)).progress_due);
	EXPECT_EQ(c.progress().done, 100u);
	// A jolt: large yaw rate.
	bool restart_reported = false;
	for (std::uint64_t k = 0; k < 20; ++k, ++i) {
		auto s = at_rest(i, 1.0, 0.0);
		s.yaw_rate = tilt::deg_per_s(50.0);
		restart_reported = c.push(s, milliseconds(0)).progress_due || restart_reported;
	}
	EXPECT_TRUE(restart_reported);
	EXPECT_GE(c.progress().restarts, 1u);
	EXPECT_LT(c.progress().done, 100u);
	capture_step st;
	for (std::uint64_t k = 0; k < 5000 && !st.finished; ++k, ++i)
		st = c.push(at_rest(i, 1.0, 0.0), milliseconds(0));
	EXPECT_EQ(c.state(), tilt::capture_state::done);
}

TEST(TiltdCapture, ContinuousMotionFails)
{
	capture_session c(part(), tilt::parse_position("level"), 100, {}, seconds(2), milliseconds(100));
	capture_step st;
	std::uint64_t i = 0;
	for (; i < 10000 && !st.finished; ++i) {
		auto s = at_rest(i);
		s.yaw_rate = tilt::deg_per_s(30.0);
		st = c.push(s, milliseconds(i));
	}
	ASSERT_TRUE(st.finished);
	EXPECT_EQ(c.state(), tilt::capture_state::failed);
	EXPECT_FALSE(c.failure().empty());
	EXPECT_LT(i, 2100u) << "fails after the 2 s timeout of sample time";
}

TEST(TiltdCapture, SimulatedPartGivesItsGravity)
{
	auto cfg = parse_dummy_scenario("gravity=0:0:-1", 7, 1000.0);
	cfg.paced = false;
	tilt::dummy_backend b(cfg);
	capture_session c(b.info(), tilt::parse_position("-z"), 300, {}, seconds(10), milliseconds(100));
	capture_step st;
	while (!st.finished)
		(void)b.read([&](const tilt::sample &s) { st = c.push(s, s.time); }, 1);
	ASSERT_EQ(c.state(), tilt::capture_state::done);
	// The part the seed draws stays within its error model (Table 1 limits): at
	// 25 °C and age 0 an axis reads offset (≤ initial_offset) + gain error
	// (≤ sensitivity · 1 g) + cross-axis coupling of the others (≤ cross_axis
	// · 1 g) + the noise of a 300-sample mean (5σ: 5 · noise_rms / √300) + one LSB.
	const tilt::error_model e = cfg.errors;
	const double noise = 5.0 * e.noise_rms.value() / 1000.0 / std::sqrt(300.0);
	const double lsb = 1.0 / 16384.0;
	const double offset = e.initial_offset.value() / 1000.0;
	EXPECT_NEAR(c.result().mean[2].value(), -1.0, offset + e.sensitivity + noise + lsb)
		<< "z carries gravity: -1 g";
	EXPECT_NEAR(c.result().mean[0].value(), 0.0, offset + e.cross_axis + noise + lsb);
	EXPECT_NEAR(c.result().mean[1].value(), 0.0, offset + e.cross_axis + noise + lsb);
}

// Regression: a "level" capture 10° off level used to be kept and fail only at
// Compute, as NotEnoughCaptures. It is refused when the capture ends, named.
TEST(TiltdCapture, ACaptureOffItsPositionIsRefusedNamingAxisAndDeviation)
{
	capture_session c(part(), tilt::parse_position("level"), 200, {}, seconds(10), milliseconds(100));
	// 0.174 g on x is 10° of tilt; the tolerance of a 0 g axis is about 80 mg.
	const auto st = feed(c, 1000, 0.174, 0.985);
	ASSERT_TRUE(st.finished);
	EXPECT_EQ(c.state(), tilt::capture_state::failed);
	ASSERT_NE(c.failure_error(), nullptr);
	EXPECT_STREQ(c.failure_error(), tilt1::error::implausible_capture);
	EXPECT_NE(c.failure().find("axis x"), std::string::npos) << c.failure();
	EXPECT_NE(c.failure().find("174.0 mg off"), std::string::npos) << c.failure();
	EXPECT_THROW((void)c.result(), tilt::calibration_error);
	EXPECT_EQ(c.progress().state, tilt::capture_state::failed);
}

TEST(TiltdCapture, ACaptureWithinTheSpecifiedErrorsIsKept)
{
	// 40 mg off on x: within what offset and drift allow a part in spec.
	capture_session c(part(), tilt::parse_position("level"), 200, {}, seconds(10), milliseconds(100));
	ASSERT_TRUE(feed(c, 1000, 0.040, 1.0).finished);
	EXPECT_EQ(c.state(), tilt::capture_state::done);
	EXPECT_EQ(c.failure_error(), nullptr);
	EXPECT_NEAR(c.result().mean[0].value(), 0.040, 1e-12);
}

TEST(TiltdCapture, MotionFailureIsNamedNotStationary)
{
	capture_session c(part(), tilt::parse_position("level"), 100, {}, seconds(1), milliseconds(100));
	capture_step st;
	for (std::uint64_t i = 0; i < 5000 && !st.finished; ++i) {
		auto s = at_rest(i);
		s.yaw_rate = tilt::deg_per_s(30.0);
		st = c.push(s, milliseconds(i));
	}
	ASSERT_TRUE(st.finished);
	ASSERT_NE(c.failure_error(), nullptr);
	EXPECT_STREQ(c.failure_error(), tilt1::error::not_stationary);
}

// Regression: tiltd's captures always said their temperature was measured.
TEST(TiltdCapture, TemperatureIsKnownOnlyWhenThePartHasASensor)
{
	capture_session with(part(true), tilt::parse_position("level"), 100, {}, seconds(10),
			     milliseconds(100));
	ASSERT_TRUE(feed(with, 1000, 0.0, 1.0).finished);
	EXPECT_TRUE(with.result().temperature_known);

	capture_session without(part(false), tilt::parse_position("level"), 100, {}, seconds(10),
				milliseconds(100));
	ASSERT_TRUE(feed(without, 1000, 0.0, 1.0).finished);
	EXPECT_FALSE(without.result().temperature_known);
}

TEST(TiltdCapture, TheSimulatedPartTiltedTenDegreesIsNotLevel)
{
	auto cfg = parse_dummy_scenario("pitch=10", 7, 1000.0);
	cfg.paced = false;
	tilt::dummy_backend b(cfg);
	capture_session c(b.info(), tilt::parse_position("level"), 300, {}, seconds(10), milliseconds(100));
	capture_step st;
	while (!st.finished)
		(void)b.read([&](const tilt::sample &s) { st = c.push(s, s.time); }, 1);
	ASSERT_EQ(c.state(), tilt::capture_state::failed);
	EXPECT_STREQ(c.failure_error(), tilt1::error::implausible_capture);
	EXPECT_NE(c.failure().find("axis x"), std::string::npos) << c.failure();
}

TEST(TiltdDummyScenario, SpecIsParsedAndErrorsAreNamed)
{
	const auto c = parse_dummy_scenario("pitch=3, roll=-2,temp=40,axes=2,loss=5", 3, 500.0);
	EXPECT_EQ(c.start.pitch.value(), 3.0);
	EXPECT_EQ(c.start.roll.value(), -2.0);
	EXPECT_EQ(c.temperature.value(), 40.0);
	EXPECT_EQ(c.accel_axes, 2u);
	EXPECT_EQ(c.sample_rate_hz, 500.0);
	EXPECT_TRUE(c.paced);
	ASSERT_TRUE(c.device_loss_at.has_value());
	EXPECT_EQ(*c.device_loss_at, seconds(5));
	EXPECT_FALSE(parse_dummy_scenario("demo", 1, 0).scenario.empty());
	EXPECT_THROW((void)parse_dummy_scenario("gravity=1:0", 1, 0), tilt::backend_error);
	EXPECT_THROW((void)parse_dummy_scenario("pitch=up", 1, 0), tilt::backend_error);
	EXPECT_THROW((void)parse_dummy_scenario("wobble=1", 1, 0), tilt::backend_error);
}
