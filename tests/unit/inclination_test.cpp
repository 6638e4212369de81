// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "tilt/inclination.hpp"

using namespace tilt;

namespace {
double sind(double d) { return std::sin(d * std::numbers::pi / 180.0); }
double cosd(double d) { return std::cos(d * std::numbers::pi / 180.0); }
} // namespace

TEST(Inclination, SingleAxisAsin)
{
	EXPECT_NEAR(single_axis_inclination(g_force(0.5)).angle.value(), 30.0, 1e-12);
	EXPECT_NEAR(single_axis_inclination(g_force(-0.5)).angle.value(), -30.0, 1e-12);
	EXPECT_EQ(single_axis_inclination(g_force(0.0)).angle.value(), 0.0);
	EXPECT_FALSE(single_axis_inclination(g_force(0.999999)).saturated);
	// The article's worst cases: 129 mg → 7.41°, 22.4 mg → 1.28°.
	EXPECT_NEAR(single_axis_inclination(g_force(0.129)).angle.value(), 7.41, 0.005);
	EXPECT_NEAR(single_axis_inclination(g_force(0.0224)).angle.value(), 1.28, 0.005);
}

TEST(Inclination, SingleAxisAtAndBeyondOneG)
{
	for (double a : {1.0, 1.03, 2.0}) {
		const auto r = single_axis_inclination(g_force(a));
		EXPECT_EQ(r.angle.value(), 90.0);
		EXPECT_TRUE(r.saturated);
		const auto n = single_axis_inclination(g_force(-a));
		EXPECT_EQ(n.angle.value(), -90.0);
		EXPECT_TRUE(n.saturated);
	}
	EXPECT_TRUE(single_axis_inclination(g_force(std::nan(""))).saturated);
}

TEST(Inclination, DualAxisAtan2KeepsItsSensitivityOver360Degrees)
{
	for (double d : {-170.0, -90.0, -30.0, 0.0, 45.0, 90.0, 135.0})
		EXPECT_NEAR(dual_axis_inclination(g_force(sind(d)), g_force(cosd(d))).value(), d, 1e-9);
	// Scale errors common to both axes cancel.
	EXPECT_NEAR(dual_axis_inclination(g_force(1.05 * sind(20)), g_force(1.05 * cosd(20))).value(),
		    20.0, 1e-9);
}

TEST(Inclination, TriAxisPitchAndRollConvention)
{
	// Nose up 10°, left side up 5°: (sin θ, cos θ sin φ, cos θ cos φ).
	const double th = 10, ph = 5;
	const auto a = tri_axis_attitude(
		{g_force(sind(th)), g_force(cosd(th) * sind(ph)), g_force(cosd(th) * cosd(ph))});
	EXPECT_NEAR(a.pitch.value(), 10.0, 1e-9);
	EXPECT_NEAR(a.roll.value(), 5.0, 1e-9);
	EXPECT_FALSE(a.saturated);
	// Upside down: roll 180°, still a defined pitch.
	const auto u = tri_axis_attitude({g_force(0), g_force(0), g_force(-1)});
	EXPECT_NEAR(std::fabs(u.roll.value()), 180.0, 1e-9);
	EXPECT_NEAR(u.pitch.value(), 0.0, 1e-9);
	// Nose straight up.
	EXPECT_NEAR(tri_axis_attitude({g_force(1), g_force(0), g_force(0)}).pitch.value(), 90.0, 1e-9);
	// Magnitude does not matter (a gain error common to all axes).
	const auto s = tri_axis_attitude({g_force(0.5 * 1.2), g_force(0), g_force(cosd(30) * 1.2)});
	EXPECT_NEAR(s.pitch.value(), 30.0, 1e-9);
	EXPECT_TRUE(tri_axis_attitude({g_force(0), g_force(0), g_force(0)}).saturated);
}

TEST(Inclination, TwoAxisPartReconstructsZ)
{
	const auto a = two_axis_attitude(g_force(sind(10)), g_force(cosd(10) * sind(5)));
	EXPECT_NEAR(a.pitch.value(), 10.0, 1e-9);
	EXPECT_NEAR(a.roll.value(), 5.0, 1e-9);
	EXPECT_FALSE(a.saturated);
	EXPECT_NEAR(reconstruct_z(g_force(0.6), g_force(0.0)).value(), 0.8, 1e-12);
	// Beyond 1 g in the plane: z cannot exist.
	const auto s = two_axis_attitude(g_force(0.8), g_force(0.7));
	EXPECT_TRUE(s.saturated);
	EXPECT_EQ(reconstruct_z(g_force(0.8), g_force(0.7)).value(), 0.0);
	EXPECT_NEAR(two_axis_attitude(g_force(1.0), g_force(0.0)).pitch.value(), 90.0, 1e-9);
}
