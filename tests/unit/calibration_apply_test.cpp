// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "tilt/calibration.hpp"
#include "tilt/error.hpp"

using namespace tilt;

TEST(CalibrationApply, IdentityLeavesReadingsAlone)
{
	calibration cal;
	auto out = cal.apply({g_force(0.1), g_force(-0.2), g_force(0.97)}, celsius(60));
	EXPECT_DOUBLE_EQ(out[0].value(), 0.1);
	EXPECT_DOUBLE_EQ(out[1].value(), -0.2);
	EXPECT_DOUBLE_EQ(out[2].value(), 0.97);
}

TEST(CalibrationApply, OffsetGainAndTemperature)
{
	calibration cal;
	cal.accel_axes = 2;
	cal.axis[0].offset = {0.0001, 0.002, 0.015}; // g at dT
	cal.axis[0].gain = {0.0, 0.0, 1.03};
	// At 35 °C: dT = 10, offset = 0.01 + 0.02 + 0.015 = 0.045 g
	auto out = cal.apply({g_force(0.045 + 1.03 * 0.5), g_force(0.3), g_force(0.9)}, celsius(35));
	EXPECT_NEAR(out[0].value(), 0.5, 1e-12);
	EXPECT_NEAR(out[1].value(), 0.3, 1e-12);
	EXPECT_EQ(out[2].value(), 0.0); // a 2-axis part has no z
}

TEST(CalibrationApply, LinearityTermIsRemoved)
{
	calibration cal;
	cal.axis[0].k3 = 0.01;
	// raw 0.5 → 0.5 - 0.01·0.125
	auto out = cal.apply({g_force(0.5), g_force(0), g_force(1)}, celsius(25));
	EXPECT_NEAR(out[0].value(), 0.5 - 0.00125, 1e-12);
}

TEST(CalibrationSteps, NamesRoundTripAndUnknownIsRefused)
{
	const std::uint32_t s = step_flip | step_temp_offset | step_linearity;
	EXPECT_EQ(steps_to_string(s), "flip+temp-offset+linearity");
	EXPECT_EQ(steps_from_string("flip+temp-offset+linearity"), s);
	EXPECT_EQ(steps_to_string(0), "uncalibrated");
	EXPECT_THROW((void)steps_from_string("flip+magic"), calibration_error);
}
