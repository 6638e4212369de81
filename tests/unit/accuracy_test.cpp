// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "tilt/accuracy.hpp"

using namespace tilt;

namespace {
calibration flip_with_temperature(std::initializer_list<double> points)
{
	calibration c;
	c.steps = step_flip | step_temp_offset;
	c.reference_temperature = celsius(25);
	for (double p : points)
		c.temperature_points.push_back(celsius(p));
	return c;
}
} // namespace

TEST(Accuracy, UncalibratedIsTable1Before)
{
	const auto e = estimate_accuracy(calibration{}, milli_g(4), 1, celsius(25), degrees(0));
	EXPECT_NEAR(e.budget.total.value(), 129.0, 1e-9);
	EXPECT_NEAR(e.accuracy.value(), 7.41, 0.01);
}

TEST(Accuracy, FlipAndThreePointCompensationIsTable1After)
{
	const auto cal = flip_with_temperature({-40, 25, 85});
	const auto e = estimate_accuracy(cal, milli_g(4), 100, celsius(25), degrees(0));
	EXPECT_NEAR(e.budget.total.value(), 22.4, 1e-9);
	EXPECT_NEAR(e.accuracy.value(), 1.28, 0.005);
	// Linearity removes the 10 mg; residual_rms takes its place.
	auto lin = cal;
	lin.steps |= step_linearity;
	lin.residual_rms = milli_g(0.5);
	EXPECT_NEAR(estimate_accuracy(lin, milli_g(4), 100, celsius(25), degrees(0)).budget.total.value(),
		    12.9, 1e-9);
}

TEST(Accuracy, OffsetDriftGrowsWithDistanceFromTheCalibrationPoints)
{
	calibration one;
	one.steps = step_flip;
	one.temperature_points = {celsius(25)};
	// 10 + 40 · d / 80
	EXPECT_NEAR(offset_variation_at(one, celsius(25)).value(), 10.0, 1e-12);
	EXPECT_NEAR(offset_variation_at(one, celsius(65)).value(), 30.0, 1e-12);
	EXPECT_NEAR(offset_variation_at(one, celsius(-15)).value(), 30.0, 1e-12);
	EXPECT_NEAR(offset_variation_at(one, celsius(125)).value(), 50.0, 1e-12);

	const auto three = flip_with_temperature({-40, 25, 85});
	EXPECT_NEAR(offset_variation_at(three, celsius(60)).value(), 10.0, 1e-12);
	EXPECT_NEAR(offset_variation_at(three, celsius(105)).value(), 20.0, 1e-12);

	const auto two = flip_with_temperature({25, 85});
	EXPECT_NEAR(offset_variation_at(two, celsius(50)).value(), 20.0, 1e-12);
	EXPECT_NEAR(offset_variation_at(two, celsius(-55)).value(), 50.0, 1e-12);

	EXPECT_NEAR(offset_variation_at(calibration{}, celsius(25)).value(), 50.0, 1e-12);
	const auto hot = estimate_accuracy(one, milli_g(4), 100, celsius(85), degrees(0));
	const auto amb = estimate_accuracy(one, milli_g(4), 100, celsius(25), degrees(0));
	EXPECT_GT(hot.accuracy.value(), amb.accuracy.value());
}

TEST(Accuracy, NoiseAndAveraging)
{
	const auto cal = flip_with_temperature({-40, 25, 85});
	const auto a1 = estimate_accuracy(cal, milli_g(4), 1, celsius(25), degrees(0));
	const auto a100 = estimate_accuracy(cal, milli_g(4), 100, celsius(25), degrees(0));
	EXPECT_NEAR(a1.budget.noise.value(), 24.0, 1e-12);
	EXPECT_NEAR(a100.budget.noise.value(), 2.4, 1e-12);
	accuracy_model k3;
	k3.k_sigma = 3;
	EXPECT_NEAR(estimate_accuracy(cal, milli_g(4), 1, celsius(25), degrees(0), k3).budget.noise.value(),
		    12.0, 1e-12);
}

TEST(Accuracy, SlopeOfAsinAtTheCurrentAngle)
{
	// Small error: dθ = dA / cos θ.
	const double e = 0.001;
	for (double deg : {0.0, 30.0, 60.0}) {
		const double expect = e / std::cos(deg * std::numbers::pi / 180) * 180 / std::numbers::pi;
		EXPECT_NEAR(angle_error(g_force(e), degrees(deg)).value(), expect, expect * 0.01) << deg;
		EXPECT_NEAR(angle_error(g_force(e), degrees(-deg)).value(), expect, expect * 0.01) << deg;
	}
	EXPECT_NEAR(angle_error(g_force(0.129), degrees(0)).value(), 7.41, 0.01);
	// Near 90° the angle is bounded by the range of asin.
	const auto top = angle_error(g_force(0.1), degrees(89));
	EXPECT_GT(top.value(), 20.0);
	EXPECT_LE(top.value(), 90.0);
	const auto cal = flip_with_temperature({-40, 25, 85});
	EXPECT_GT(estimate_accuracy(cal, milli_g(4), 100, celsius(25), degrees(30)).accuracy.value(),
		  estimate_accuracy(cal, milli_g(4), 100, celsius(25), degrees(0)).accuracy.value());
}
