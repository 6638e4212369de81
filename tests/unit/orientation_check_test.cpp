// SPDX-License-Identifier: MIT
// A capture is checked against its claimed position with the part's specified
// limits: a part 5° off level is not "level", a part at the corners of Table 1 in
// the right position always is.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "tilt/calibrate.hpp"
#include "tilt/orientation_check.hpp"
#include "tilt/part_model.hpp"

using namespace tilt;

namespace {

double rad(double deg) { return deg * std::numbers::pi / 180.0; }

// A capture of 1000 samples with the specified 4 mg of noise.
capture_result capture_at(const char *where, const std::array<g_force, 3> &mean)
{
	capture_result c;
	c.where = parse_position(where);
	c.mean = mean;
	c.samples = 1000;
	c.noise_rms = {milli_g(4.0), milli_g(4.0), milli_g(4.0)};
	return c;
}

// An ideal part tilted nose up by deg, which reads sin on x and cos on z.
capture_result tilted_level(double deg)
{
	return capture_at("level", {g_force(std::sin(rad(deg))), g_force(0.0), g_force(std::cos(rad(deg)))});
}

std::string refusal(const capture_result &c, unsigned axes = 3)
{
	try {
		check_orientation(c, axes);
	} catch (const implausible_capture_error &e) {
		return e.what();
	}
	return {};
}

} // namespace

TEST(OrientationCheck, ToleranceIsTheSumOfTheSpecifiedErrors)
{
	// Table 1: 15 mg offset + 50 mg variation + 30 mg gain at 1 g + 10 mg
	// nonlinearity (4/3 of it within ±1 g) + 0.1 % cross-axis + 6σ/√n.
	const capture_result c = tilted_level(0.0);
	const double noise = 6.0 * 0.004 / std::sqrt(1000.0);
	const double zero_g = 0.015 + 0.050 + 0.010 * 4.0 / 3.0 + 0.001 + noise;
	EXPECT_NEAR(orientation_tolerance(c, 0).value(), zero_g, 1e-12);
	EXPECT_NEAR(orientation_tolerance(c, 2).value(), zero_g - 0.001 + 0.030, 1e-12);
	// Tens of mg: a few degrees, not the 17° a 0.3 g tolerance allowed.
	EXPECT_LT(orientation_tolerance(c, 0).value(), std::sin(rad(5.0)));
	EXPECT_GT(orientation_tolerance(c, 0).value(), std::sin(rad(3.0)));
}

TEST(OrientationCheck, FiveDegreesOffLevelIsRefusedNamingAxisAndDeviation)
{
	const std::string why = refusal(tilted_level(5.0));
	ASSERT_FALSE(why.empty()) << "a part 5° nose up passed as level";
	EXPECT_NE(why.find("level"), std::string::npos) << why;
	EXPECT_NE(why.find("axis x"), std::string::npos) << why;
	EXPECT_NE(why.find("87.2 mg off"), std::string::npos) << why; // sin 5° = 87.16 mg
	EXPECT_NE(why.find("80.1 mg"), std::string::npos) << why;
	// 17°, what the old 0.3 g tolerance let through.
	EXPECT_FALSE(refusal(tilted_level(17.0)).empty());
}

TEST(OrientationCheck, AFewDegreesWithinTheSpecificationPass)
{
	EXPECT_EQ(refusal(tilted_level(2.0)), "");
	EXPECT_EQ(refusal(tilted_level(-3.0)), "");
}

TEST(OrientationCheck, WrongLabelAndNonFiniteMeanAreRefused)
{
	// +x held, labelled +y.
	const std::string why = refusal(capture_at("+y", {g_force(1.0), g_force(0.0), g_force(0.0)}));
	EXPECT_NE(why.find("axis x"), std::string::npos) << why;
	EXPECT_NE(why.find("not held in that position"), std::string::npos) << why;
	const std::string nan = refusal(capture_at("level", {g_force(std::nan("")), g_force(0.0), g_force(1.0)}));
	EXPECT_NE(nan.find("no valid mean"), std::string::npos) << nan;
}

TEST(OrientationCheck, ATwoAxisPartIsCheckedOnItsTwoAxes)
{
	// z of an ADXC1500 is 0 g (absent): never compared with the 1 g of level.
	capture_result c = capture_at("level", {g_force(0.01), g_force(-0.02), g_force(0.0)});
	EXPECT_EQ(refusal(c, 2), "");
	c.mean[1] = g_force(0.2);
	EXPECT_NE(refusal(c, 2).find("axis y"), std::string::npos);
}

TEST(OrientationCheck, CornerPartsInTheRightPositionAlwaysPass)
{
	// Every term at its Table 1 limit with every sign, at the temperature ends and
	// fully aged: the worst a part within its specification reads.
	const error_model model;
	const std::chrono::nanoseconds aged = model.ageing_time;
	for (int sx : {-1, 1})
		for (int sy : {-1, 1})
			for (int sz : {-1, 1}) {
				const part p = make_corner_part(model, {sx, sy, sz});
				for (double t : {-40.0, 25.0, 105.0})
					for (const char *w : {"level", "+x", "-x", "+y", "-y", "+z", "-z",
							      "angle:-30", "angle:45", "roll:30", "roll:-60"}) {
						const position where = parse_position(w);
						std::array<g_force, 3> m{};
						for (std::size_t i = 0; i < 3; ++i)
							m[i] = p.expected(i, where.expected(), celsius(t), aged);
						EXPECT_EQ(refusal(capture_at(w, m)), "")
							<< w << " at " << t << " °C, signs " << sx << sy << sz;
					}
			}
}

TEST(OrientationCheck, DrawnPartsInTheRightPositionPass)
{
	const error_model model;
	for (std::uint64_t seed = 1; seed <= 300; ++seed) {
		const part p = draw_part(model, seed);
		for (double t : {-40.0, 25.0, 105.0})
			for (const char *w : {"level", "+x", "-x", "+y", "-y", "-z"}) {
				const position where = parse_position(w);
				std::array<g_force, 3> m{};
				for (std::size_t i = 0; i < 3; ++i)
					m[i] = p.expected(i, where.expected(), celsius(t), model.ageing_time);
				ASSERT_EQ(refusal(capture_at(w, m)), "") << "seed " << seed << " " << w << " " << t;
			}
	}
}

TEST(OrientationCheck, CalibrateRefusesAnImplausibleCaptureByName)
{
	// What tiltd's Compute and `tiltctl calibrate` run: the refusal is the
	// implausible_capture_error, not a "not enough captures".
	calibrate_options o;
	o.method = calibration_method::zero;
	try {
		(void)calibrate({tilted_level(5.0)}, o);
		FAIL() << "a zero calibration from a part 5° off level";
	} catch (const implausible_capture_error &e) {
		const std::string why = e.what();
		EXPECT_EQ(why.rfind("capture 1 of 1: ", 0), 0u) << why;
		EXPECT_NE(why.find("axis x"), std::string::npos) << why;
	}
	EXPECT_NO_THROW((void)calibrate({tilted_level(1.0)}, o));
}
