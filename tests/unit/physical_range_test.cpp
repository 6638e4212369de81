// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tilt/physical_range.hpp"

using namespace tilt;

namespace {
sample level()
{
	sample s;
	s.accel = {g_force(0.0), g_force(0.0), g_force(1.0)};
	return s;
}
} // namespace

TEST(PhysicalRange, TheRegistersFullScaleIsIn)
{
	sample s = level();
	EXPECT_TRUE(in_physical_range(s));
	// -32768 LSB through the IIO scale 0.000598550 m/s² reads a hair beyond -2 g.
	s.accel[0] = g_force(-32768 * 0.000598550 / 9.80665);
	s.accel[1] = g_force(32767.0 / 16384.0);
	s.yaw_rate = deg_per_s(-32768.0 / 80.0);
	s.temperature = celsius(25.0 + 32767 * 0.004);
	EXPECT_TRUE(in_physical_range(s));
	s.temperature = celsius(25.0 - 32768 * 0.004);
	EXPECT_TRUE(in_physical_range(s));
}

TEST(PhysicalRange, BeyondItOrNotFiniteIsOut)
{
	for (double bad : {2.01, -2.5, 1e200, 1e308, std::numeric_limits<double>::infinity(),
			   std::nan("")}) {
		for (std::size_t i = 0; i < 3; ++i) {
			sample s = level();
			s.accel[i] = g_force(bad);
			EXPECT_FALSE(in_physical_range(s)) << bad << " on axis " << i;
		}
		sample s = level();
		s.yaw_rate = deg_per_s(bad * 1000.0);
		EXPECT_FALSE(in_physical_range(s)) << bad << " °/s";
		s = level();
		s.temperature = celsius(bad * 100.0);
		EXPECT_FALSE(in_physical_range(s)) << bad << " °C";
	}
}

TEST(PhysicalRange, TheAbsentZOfATwoAxisPartIsNotLookedAt)
{
	sample s = level();
	s.accel_axes = 2;
	s.accel[2] = g_force(std::nan(""));
	EXPECT_TRUE(in_physical_range(s));
}
