// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <vector>

#include "synthetic_part.hpp"
#include "tilt/error.hpp"
#include "tilt/flip.hpp"

using namespace tilt;

namespace {
// What the article prints: Gain = 0.5 × (A₊ − A₋) / 2.
double article_printed_gain(double plus, double minus)
{
	return 0.5 * (plus - minus) / 2.0;
}
} // namespace

TEST(Flip, RecoversOffsetAndGainOfOneAxis)
{
	// A_out = offset + gain · A_actual with offset 15 mg and gain 1.03:
	// +1 g → 1.045, −1 g → −1.015.
	const auto f = flip_fit(g_force(1.045), g_force(-1.015));
	EXPECT_NEAR(f.offset.value(), 0.015, 1e-12);
	EXPECT_NEAR(f.gain, 1.03, 1e-12);
}

TEST(Flip, ArticlePrintedGainIsOffByTwoAndTheCorrectedOneIsNot)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	const auto up = part.capture(position{position::kind::x_up}, celsius(25.0));
	const auto down = part.capture(position{position::kind::x_down}, celsius(25.0));
	const double p = up.mean[0].value();
	const double m = down.mean[0].value();

	const double printed = article_printed_gain(p, m);
	EXPECT_NEAR(printed, 1.030 / 2.0, 1e-9);
	EXPECT_NEAR(1.030 / printed, 2.0, 1e-9);
	const auto f = flip_fit(g_force(p), g_force(m));
	EXPECT_NEAR(f.gain, 1.030, 1e-9);
	EXPECT_NEAR(f.offset.value(), 0.015, 1e-9);

	// Corrected reading of a 30° slope: sin 30° = 0.5 with the right gain, 1.0
	// (a nonsensical 90°) with the printed one.
	const double raw = part.raw(position{position::kind::angle, degrees(30)}.expected(),
				    celsius(25.0))[0].value();
	EXPECT_NEAR((raw - f.offset.value()) / f.gain, 0.5, 1e-9);
	EXPECT_NEAR((raw - f.offset.value()) / printed, 1.0, 1e-9);
}

TEST(Flip, SwappedOrDeadCapturesAreRefused)
{
	EXPECT_THROW((void)flip_fit(g_force(-1.0), g_force(1.0)), calibration_error);
	EXPECT_THROW((void)flip_fit(g_force(0.01), g_force(0.0)), calibration_error);
}

TEST(Zero, OffsetsFromALevelCapture)
{
	const std::vector<g_force> xs{g_force(0.010), g_force(0.012), g_force(0.014)};
	EXPECT_NEAR(mean_of(xs).value(), 0.012, 1e-15);
	EXPECT_THROW((void)mean_of(std::vector<g_force>{}), calibration_error);

	const auto off = zero_g_offsets({g_force(0.012), g_force(-0.02), g_force(1.03)}, axis_z);
	EXPECT_NEAR(off[0].value(), 0.012, 1e-15);
	EXPECT_NEAR(off[1].value(), -0.02, 1e-15);
	EXPECT_NEAR(off[2].value(), 0.03, 1e-12);

	// A 2-axis part: z does not exist.
	const auto off2 = zero_g_offsets({g_force(0.012), g_force(-0.02), g_force(0.5)}, axis_z, 2);
	EXPECT_EQ(off2[2].value(), 0.0);
	// Part mounted with x up: x sees the 1 g.
	const auto offx = zero_g_offsets({g_force(0.98), g_force(0.001), g_force(0.002)}, axis_x);
	EXPECT_NEAR(offx[0].value(), -0.02, 1e-12);
}
