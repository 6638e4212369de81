// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <random>

#include "tilt/stationarity.hpp"

using namespace tilt;

namespace {
sample at_rest(std::mt19937_64 &rng, double noise = 0.004)
{
	std::normal_distribution<double> n(0.0, noise);
	sample s;
	s.accel = {g_force(n(rng)), g_force(n(rng)), g_force(1.0 + n(rng))};
	return s;
}
} // namespace

TEST(Stationarity, QuietPartStaysAtRest)
{
	std::mt19937_64 rng(1);
	stationarity_detector d;
	for (int i = 0; i < 5000; ++i)
		ASSERT_TRUE(d.push(at_rest(rng)));
	EXPECT_EQ(d.motion_events(), 0u);
	// 3 axes of 4 mg: √3 · 4 ≈ 6.9 mg.
	EXPECT_NEAR(d.accel_rms().value(), 6.9, 1.5);
}

TEST(Stationarity, GyroRateStartsMotionAtOnceAndHysteresisEndsIt)
{
	std::mt19937_64 rng(2);
	stationarity_config cfg;
	cfg.settle = 10;
	stationarity_detector d(cfg);
	for (int i = 0; i < 100; ++i)
		d.push(at_rest(rng));
	auto s = at_rest(rng);
	s.yaw_rate = deg_per_s(2.5);
	EXPECT_FALSE(d.push(s));
	EXPECT_TRUE(d.changed());
	EXPECT_EQ(d.motion_events(), 1u);
	// Between the leave (1.4 °/s) and enter (2 °/s) thresholds: still moving.
	for (int i = 0; i < 50; ++i) {
		s = at_rest(rng);
		s.yaw_rate = deg_per_s(1.8);
		EXPECT_FALSE(d.push(s));
	}
	// Quiet again: rest after exactly `settle` quiet samples.
	for (int i = 0; i < 9; ++i)
		EXPECT_FALSE(d.push(at_rest(rng))) << i;
	EXPECT_TRUE(d.push(at_rest(rng)));
	EXPECT_TRUE(d.changed());
	EXPECT_EQ(d.motion_events(), 1u);
}

TEST(Stationarity, AccelerometerShakeIsMotion)
{
	std::mt19937_64 rng(3);
	stationarity_detector d;
	for (int i = 0; i < 100; ++i)
		d.push(at_rest(rng));
	// A door slam: 0.2 g on x for a few samples, no rotation.
	bool moved = false;
	for (int i = 0; i < 5; ++i) {
		auto s = at_rest(rng);
		s.accel[0] += g_force(0.2);
		moved = moved || !d.push(s);
	}
	EXPECT_TRUE(moved);
	// Heavy vibration (engine running, 30 mg rms) is motion too.
	stationarity_detector v;
	int moving = 0;
	for (int i = 0; i < 500; ++i)
		moving += v.push(at_rest(rng, 0.030)) ? 0 : 1;
	EXPECT_GT(moving, 400);
	v.reset();
	EXPECT_TRUE(v.stationary());
	EXPECT_EQ(v.motion_events(), 0u);
}
