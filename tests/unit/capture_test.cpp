// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_part.hpp"
#include "tilt/capture.hpp"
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

TEST(Position, ExpectedVectors)
{
	const auto a = parse_position("angle:30").expected();
	EXPECT_NEAR(a[0].value(), 0.5, 1e-15);
	EXPECT_NEAR(a[2].value(), std::sqrt(3.0) / 2, 1e-15);
	EXPECT_EQ(parse_position("-x").expected()[0].value(), -1.0);
	EXPECT_EQ(parse_position("level").expected(), parse_position("+z").expected());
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
