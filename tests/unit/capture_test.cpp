// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_part.hpp"
#include "tilt/capture.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"

using namespace tilt;
using namespace std::chrono_literals;

TEST(Position, ParseAndFormat)
{
	for (const char *n : {"level", "+x", "-x", "+y", "-y", "+z", "-z", "angle:30", "angle:-12.5",
			      "angle:90"})
		EXPECT_EQ(to_string(parse_position(n)), n);
	EXPECT_EQ(parse_position("-y").where, position::kind::y_down);
	EXPECT_EQ(parse_position("angle:-12.5").angle.value(), -12.5);
	for (const char *bad : {"", "x", "+w", "angle:", "angle:abc", "angle:91", "angle:30deg"})
		EXPECT_THROW((void)parse_position(bad), calibration_error) << bad;
}

TEST(Position, RollAndThePitchAlias)
{
	for (const char *n : {"roll:30", "roll:-12.5", "roll:90", "roll:0"})
		EXPECT_EQ(to_string(parse_position(n)), n);
	EXPECT_EQ(parse_position("roll:-12.5").where, position::kind::roll);
	EXPECT_EQ(parse_position("roll:-12.5").angle.value(), -12.5);
	// pitch: is another spelling of angle:, which stays the written form.
	EXPECT_EQ(parse_position("pitch:7.5"), parse_position("angle:7.5"));
	EXPECT_EQ(to_string(parse_position("pitch:7.5")), "angle:7.5");
	EXPECT_NE(parse_position("roll:10"), parse_position("angle:10"));
	EXPECT_TRUE(parse_position("roll:10").tilted());
	EXPECT_TRUE(parse_position("angle:10").tilted());
	EXPECT_FALSE(parse_position("+y").tilted());
	for (const char *bad : {"roll:", "roll:91", "roll:-90.5", "roll:x", "pitch:", "pitch:100", "yaw:10"})
		EXPECT_THROW((void)parse_position(bad), calibration_error) << bad;
}

TEST(Position, ExpectedVectors)
{
	const auto a = parse_position("angle:30").expected();
	EXPECT_NEAR(a[0].value(), 0.5, 1e-15);
	EXPECT_NEAR(a[2].value(), std::sqrt(3.0) / 2, 1e-15);
	EXPECT_EQ(parse_position("-x").expected()[0].value(), -1.0);
	EXPECT_EQ(parse_position("level").expected(), parse_position("+z").expected());
	const auto r = parse_position("roll:30").expected();
	EXPECT_EQ(r[0].value(), 0.0);
	EXPECT_NEAR(r[1].value(), 0.5, 1e-15);
	EXPECT_NEAR(r[2].value(), std::sqrt(3.0) / 2, 1e-15);
}

TEST(Position, TiltsFollowTheSimulatorsOrientationConvention)
{
	// angle:DEG is the part at pitch DEG, roll:DEG at roll DEG (inclination.hpp).
	for (double deg : {-60.0, -12.5, 0.0, 30.0, 90.0}) {
		const auto pitch = gravity_in_sensor_frame({degrees(deg), degrees(0.0)});
		const auto roll = gravity_in_sensor_frame({degrees(0.0), degrees(deg)});
		const auto a = position{position::kind::angle, degrees(deg)}.expected();
		const auto r = position{position::kind::roll, degrees(deg)}.expected();
		for (std::size_t i = 0; i < 3; ++i) {
			EXPECT_NEAR(a[i].value(), pitch[i].value(), 1e-15) << deg;
			EXPECT_NEAR(r[i].value(), roll[i].value(), 1e-15) << deg;
		}
	}
}

TEST(Capture, CollectsTheMeanOfAStillPart)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	part.noise_rms = 0.004;
	orientation_capture cap(parse_position("+x"), 500);
	capture_progress p;
	std::chrono::nanoseconds t{};
	int pushed = 0;
	while (!cap.finished()) {
		p = cap.push(part.read(cap.where(), celsius(30), t));
		t += 1ms;
		++pushed;
	}
	EXPECT_EQ(pushed, 500);
	EXPECT_EQ(p.state, capture_state::done);
	EXPECT_EQ(p.done, 500u);
	EXPECT_EQ(p.total, 500u);
	const auto r = cap.result();
	EXPECT_EQ(r.samples, 500u);
	EXPECT_EQ(r.restarts, 0u);
	EXPECT_EQ(r.temperature, celsius(30));
	EXPECT_NEAR(r.mean[0].value(), 0.015 + 1.03, 4 * 0.004 / std::sqrt(500.0));
	EXPECT_NEAR(r.mean[1].value(), -0.012, 4 * 0.004 / std::sqrt(500.0));
	EXPECT_NEAR(r.noise_rms[0].value(), 4.0, 0.5);
	// Further samples are ignored.
	EXPECT_EQ(cap.push(part.read(cap.where(), celsius(30), t)).state, capture_state::done);
}

TEST(Capture, MotionRestartsTheCount)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	part.noise_rms = 0.002;
	orientation_capture cap(parse_position("level"), 200);
	std::chrono::nanoseconds t{};
	for (int i = 0; i < 150; ++i, t += 1ms)
		cap.push(part.read(cap.where(), celsius(25), t));
	EXPECT_EQ(cap.progress().done, 150u);
	// Someone bumps the bench: the gyro sees it.
	for (int i = 0; i < 20; ++i, t += 1ms) {
		auto s = part.read(cap.where(), celsius(25), t);
		s.yaw_rate = deg_per_s(15);
		s.accel[0] += g_force(0.3);
		cap.push(s);
	}
	EXPECT_EQ(cap.progress().done, 0u);
	EXPECT_EQ(cap.progress().restarts, 1u);
	std::size_t n = 0;
	while (!cap.finished() && n < 10000) {
		cap.push(part.read(cap.where(), celsius(25), t));
		t += 1ms;
		++n;
	}
	ASSERT_EQ(cap.state(), capture_state::done);
	const auto r = cap.result();
	EXPECT_EQ(r.restarts, 1u);
	// The bump is not in the mean.
	EXPECT_NEAR(r.mean[0].value(), 0.015, 0.001);
}

TEST(Capture, FailsAfterTheMotionTimeout)
{
	orientation_capture cap(parse_position("-z"), 100, stationarity_config{}, 2s);
	sample s;
	s.accel = {g_force(0), g_force(0), g_force(-1)};
	s.yaw_rate = deg_per_s(30);
	for (int i = 0; i < 3000 && !cap.finished(); ++i) {
		s.time = std::chrono::milliseconds(i);
		cap.push(s);
	}
	EXPECT_EQ(cap.state(), capture_state::failed);
	EXPECT_NE(cap.failure().find("-z"), std::string::npos);
	EXPECT_THROW((void)cap.result(), calibration_error);
}

TEST(Capture, SamplesBeyondThePhysicalRangeAreRejectedAndCounted)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	part.noise_rms = 0.004;
	orientation_capture cap(parse_position("+x"), 500);
	std::chrono::nanoseconds t{};
	int pushed = 0;
	while (!cap.finished()) {
		sample s = part.read(cap.where(), celsius(30), t);
		if (pushed == 100)
			s.accel[1] = g_force(1e308);
		if (pushed == 200)
			s.temperature = celsius(std::nan(""));
		cap.push(s);
		t += 1ms;
		++pushed;
	}
	EXPECT_EQ(pushed, 502);
	const auto r = cap.result();
	EXPECT_EQ(r.rejected, 2u);
	EXPECT_EQ(r.restarts, 0u) << "a rejected sample is no motion";
	EXPECT_EQ(r.samples, 500u);
	EXPECT_NEAR(r.mean[1].value(), -0.012, 4 * 0.004 / std::sqrt(500.0));
	EXPECT_EQ(r.temperature, celsius(30));
}
