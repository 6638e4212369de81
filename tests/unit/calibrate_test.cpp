// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "synthetic_part.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/error.hpp"

using namespace tilt;

namespace {

std::vector<capture_result> take(test::synthetic_part &part, std::initializer_list<const char *> where,
				 std::initializer_list<double> temps, double jitter = 0.4)
{
	std::vector<capture_result> out;
	for (double t : temps)
		for (const char *w : where)
			// A chamber point is never exactly on its setpoint.
			out.push_back(part.capture(
				parse_position(w),
				celsius(t + jitter * std::sin(static_cast<double>(out.size())))));
	return out;
}

// Worst error (mg) of the corrected reading over orientations and temperatures.
double worst_mg(const calibration &cal, const test::synthetic_part &part, unsigned axes,
		std::initializer_list<double> temps)
{
	double worst = 0.0;
	for (double t : temps)
		for (double deg = -90; deg <= 90; deg += 7.5)
			for (const char *base : {"angle", "roll"}) {
				std::array<g_force, 3> e;
				const double r = deg * std::numbers::pi / 180;
				if (std::string(base) == "angle")
					e = {g_force(std::sin(r)), g_force(0), g_force(std::cos(r))};
				else
					e = {g_force(0), g_force(std::sin(r)), g_force(std::cos(r))};
				const auto a = cal.apply(part.raw(e, celsius(t)), celsius(t));
				for (unsigned i = 0; i < axes; ++i)
					worst = std::max(worst, std::fabs(a[i].value() - e[i].value()));
			}
	return worst * 1000.0;
}

const std::initializer_list<const char *> six = {"+x", "-x", "+y", "-y", "level", "-z"};

} // namespace

TEST(Calibrate, ClustersTemperaturePoints)
{
	std::vector<capture_result> caps(6);
	const double ts[] = {24.0, 85.2, -39.5, 26.5, 84.0, -40.1};
	for (std::size_t i = 0; i < 6; ++i)
		caps[i].temperature = celsius(ts[i]);
	const auto cl = cluster_temperatures(caps, celsius(3));
	ASSERT_EQ(cl.size(), 3u);
	EXPECT_NEAR(cl[0].temperature.value(), -39.8, 1e-12);
	EXPECT_NEAR(cl[1].temperature.value(), 25.25, 1e-12);
	EXPECT_EQ(cl[2].members, (std::vector<std::size_t>{4, 1}));
}

TEST(Calibrate, SixPositionWithTemperatureAndLinearityRecoversTheWholePart)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, true, true);
	part.noise_rms = 0.004;
	auto caps = take(part, six, {-40, 25, 85});
	for (const auto &c : take(part, {"angle:-60", "angle:-30", "angle:30", "angle:60"}, {25}))
		caps.push_back(c);
	calibrate_options opt;
	opt.model = "adxc1501";
	opt.serial = "A1";
	opt.created = "2024-01-01T00:00:00Z";
	const auto cal = calibrate(caps, opt);
	EXPECT_EQ(cal.steps, step_six_position | step_temp_offset | step_temp_gain | step_linearity);
	EXPECT_EQ(cal.model, "adxc1501");
	EXPECT_EQ(cal.created, "2024-01-01T00:00:00Z");
	ASSERT_EQ(cal.temperature_points.size(), 3u);
	EXPECT_NEAR(cal.reference_temperature.value(), 25.0, 0.5);
	// Before: the raw part is tens of mg off; after: within a fraction of a mg
	// everywhere in −40…85 °C (1000-sample captures of 4 mg noise: 0.13 mg).
	EXPECT_GT(worst_mg(calibration{}, part, 3, {-40, 25, 85}), 40.0);
	EXPECT_LT(worst_mg(cal, part, 3, {-40, 0, 25, 50, 85}), 1.0);
	EXPECT_LT(cal.residual_rms.value(), 0.5);
	EXPECT_GT(cal.residual_rms.value(), 0.0);
	// One residual point per position each axis saw: x at −1, −0.866, −0.5, 0,
	// 0.5, 0.866 and +1 g (the angles and the flips); each under 1 mg here.
	ASSERT_EQ(cal.residuals[0].size(), 7u);
	for (const auto &ax : cal.residuals)
		for (const auto &p : ax)
			EXPECT_LT(p.rms.value(), 1.0) << p.expected.value();
}

TEST(Calibrate, ResidualsAreKeptPerAxisAndPosition)
{
	// An identity calibration of a part whose means are known: the residual of
	// each capture is its mean minus the position's expected value.
	auto at = [](const char *where, double x, double y, double z) {
		capture_result c;
		c.where = parse_position(where);
		c.mean = {g_force(x), g_force(y), g_force(z)};
		return c;
	};
	calibration cal;
	cal.steps = step_zero;
	const std::vector<capture_result> caps{
		at("+x", 1.003, 0.0, 0.0),   at("+x", 1.004, 0.0, 0.0), // x at +1 g: 3 and 4 mg
		at("level", 0.001, 0.0, 0.9995), // x 1 mg at 0 g; z −0.5 mg at 1 g
		at("-x", -1.002, 0.0, 0.0),  // x 2 mg at −1 g
	};
	const auto r = capture_residuals(cal, caps);
	ASSERT_EQ(r[0].size(), 3u); // −1, 0, +1 g
	EXPECT_EQ(r[0][0].expected.value(), -1.0);
	EXPECT_NEAR(r[0][0].rms.value(), 2.0, 1e-9);
	EXPECT_EQ(r[0][1].expected.value(), 0.0);
	EXPECT_NEAR(r[0][1].rms.value(), 1.0, 1e-9);
	EXPECT_NEAR(r[0][2].rms.value(), std::sqrt((9.0 + 16.0) / 2.0), 1e-9);
	// z was 0 g in the ±x captures and 1 g at level: two points.
	ASSERT_EQ(r[2].size(), 2u);
	EXPECT_NEAR(r[2][0].rms.value(), 0.0, 1e-9);
	EXPECT_EQ(r[2][1].expected.value(), 1.0);
	EXPECT_NEAR(r[2][1].rms.value(), 0.5, 1e-9);
	// The pooled figure is the rms of all twelve axis residuals.
	EXPECT_NEAR(capture_residual_rms(cal, caps).value(),
		    std::sqrt((9.0 + 16.0 + 1.0 + 0.25 + 4.0) / 12.0), 1e-9);
}

TEST(Calibrate, RollCapturesFitTheLinearityOfY)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, true, true);
	part.truth.axis[1].k2 = -0.003;
	part.truth.axis[1].k3 = 0.01;
	part.noise_rms = 0.004;
	const std::initializer_list<const char *> pitches = {"angle:-60", "angle:-30", "angle:30",
							     "angle:60"};
	auto caps = take(part, six, {-40, 25, 85});
	for (const auto &c : take(part, pitches, {25}))
		caps.push_back(c);
	// Pitch captures leave y at 0 g: its nonlinearity cannot be fitted.
	const auto pitch_only = calibrate(caps, {});
	EXPECT_EQ(pitch_only.axis[1].k2, 0.0);
	EXPECT_EQ(pitch_only.axis[1].k3, 0.0);
	EXPECT_GT(worst_mg(pitch_only, part, 3, {-40, 25, 85}), 2.0);

	for (const auto &c : take(part, {"roll:-60", "roll:-30", "roll:30", "roll:60"}, {25}))
		caps.push_back(c);
	const auto both = calibrate(caps, {});
	EXPECT_TRUE(both.steps & step_linearity);
	EXPECT_NE(both.axis[1].k3, 0.0);
	EXPECT_LT(worst_mg(both, part, 3, {-40, 0, 25, 50, 85}), 1.0);
	EXPECT_LT(both.residual_rms.value(), 0.5);
}

TEST(Calibrate, SixPositionRecoversCoefficientsOfALinearPart)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, false, true);
	// Exact setpoints: the coefficients are comparable to the truth.
	const auto caps = take(part, six, {-40, 25, 85}, 0.0);
	const auto cal = calibrate(caps, {});
	for (std::size_t i = 0; i < 3; ++i) {
		EXPECT_NEAR(cal.axis[i].offset.c, part.truth.axis[i].offset.c, 1e-9);
		EXPECT_NEAR(cal.axis[i].offset.b, part.truth.axis[i].offset.b, 1e-9);
		EXPECT_NEAR(cal.axis[i].offset.a, part.truth.axis[i].offset.a, 1e-11);
		EXPECT_NEAR(cal.axis[i].gain.c, part.truth.axis[i].gain.c, 1e-9);
		EXPECT_NEAR(cal.axis[i].gain.b, part.truth.axis[i].gain.b, 1e-9);
		for (std::size_t j = 0; j < 3; ++j)
			EXPECT_NEAR(cal.cross_axis[i][j], part.truth.cross_axis[i][j], 1e-9);
	}
	EXPECT_LT(cal.residual_rms.value(), 1e-6);
}

TEST(Calibrate, FlipOfATwoAxisPartWithTwoTemperaturePoints)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, true);
	part.truth.accel_axes = 2;
	for (auto &a : part.truth.axis)
		a.offset.a = 0.0; // a linear tempco: two points describe it
	auto caps = take(part, {"+x", "-x", "+y", "-y", "level"}, {25, 70});
	calibrate_options opt;
	opt.accel_axes = 2;
	const auto cal = calibrate(caps, opt);
	EXPECT_EQ(cal.steps, step_flip | step_temp_offset | step_temp_gain);
	EXPECT_EQ(cal.accel_axes, 2u);
	// Captures of a point lie up to 0.4 °C apart and are treated as taken at the
	// point's mean: 1.5e-4 g/°C × 0.4 °C = 0.06 mg is the floor here.
	EXPECT_LT(worst_mg(cal, part, 2, {0, 25, 70, 100}), 0.15);
	EXPECT_EQ(cal.axis[2], axis_calibration{});
}

TEST(Calibrate, ZeroOffsetOnlyFromALevelCapture)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	const auto caps = take(part, {"level"}, {25});
	const auto cal = calibrate(caps, {});
	EXPECT_EQ(cal.steps, step_zero);
	EXPECT_NEAR(cal.axis[0].offset.c, 0.015, 1e-12);
	EXPECT_NEAR(cal.axis[1].offset.c, -0.012, 1e-12);
	// z sees 1 g with a 1.2 % gain error: the zero method puts it in the offset.
	EXPECT_NEAR(cal.axis[2].offset.c, 0.030 + 0.012, 1e-12);
	EXPECT_EQ(cal.axis[0].gain.c, 1.0);
	// Level readings are now exact, the gain error remains at a slope.
	const auto a = cal.apply(caps[0].mean, caps[0].temperature);
	EXPECT_NEAR(a[0].value(), 0.0, 1e-12);
	EXPECT_GT(worst_mg(cal, part, 2, {25}), 10.0);
}

TEST(Calibrate, NamesWhatIsMissing)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	calibrate_options flip;
	flip.method = calibration_method::flip;
	try {
		(void)calibrate(take(part, {"+x", "level"}, {25}), flip);
		FAIL() << "no error";
	} catch (const calibration_error &e) {
		EXPECT_NE(std::string(e.what()).find("flip calibration of axis x needs captures at +x "
						     "and -x"),
			  std::string::npos)
			<< e.what();
		EXPECT_NE(std::string(e.what()).find("have: +x, level"), std::string::npos) << e.what();
	}
	calibrate_options six_opt;
	six_opt.method = calibration_method::six_position;
	try {
		(void)calibrate(take(part, {"+x", "-x", "+y", "-y", "level"}, {25}), six_opt);
		FAIL() << "no error";
	} catch (const calibration_error &e) {
		EXPECT_NE(std::string(e.what()).find("-z"), std::string::npos) << e.what();
	}
	calibrate_options two;
	two.accel_axes = 2;
	two.method = calibration_method::six_position;
	EXPECT_THROW((void)calibrate(take(part, {"+x", "-x"}, {25}), two), calibration_error);
	EXPECT_THROW((void)calibrate({}, {}), calibration_error);
	// Auto without level or pairs.
	EXPECT_THROW((void)calibrate(take(part, {"+x"}, {25}), {}), calibration_error);
	// A capture labelled +x that was taken at -x.
	auto wrong = take(part, {"+x", "-x", "+y", "-y", "level", "-z"}, {25});
	wrong[0].where = parse_position("-x");
	wrong[1].where = parse_position("+x");
	EXPECT_THROW((void)calibrate(wrong, {}), calibration_error);
	// Angle captures but too few angles for a linearity fit.
	auto one_angle = take(part, {"level", "angle:30"}, {25});
	EXPECT_THROW((void)calibrate(one_angle, {}), calibration_error);
}

TEST(Calibrate, MethodNames)
{
	for (const char *n : {"auto", "zero", "flip", "six-position"})
		EXPECT_EQ(to_string(parse_calibration_method(n)), n);
	EXPECT_THROW((void)parse_calibration_method("magic"), calibration_error);
}

TEST(Calibrate, CapturesWithoutATemperatureGetNoTemperaturePoint)
{
	// A file without temp_c: its samples carry a 25 °C nobody measured.
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	auto caps = take(part, six, {25}, 0.0);
	for (auto &c : caps)
		c.temperature_known = false;
	const auto cal = calibrate(caps, {});
	EXPECT_TRUE(cal.temperature_points.empty());
	EXPECT_EQ(cal.steps & (step_temp_offset | step_temp_gain), 0u);
	EXPECT_EQ(cal.steps, step_six_position);
	for (const auto &ax : cal.axis) {
		EXPECT_EQ(ax.offset.a, 0.0);
		EXPECT_EQ(ax.offset.b, 0.0);
	}
	// With measured temperatures the same captures make a temperature point.
	for (auto &c : caps)
		c.temperature_known = true;
	EXPECT_EQ(calibrate(caps, {}).temperature_points.size(), 1u);
}

TEST(Calibrate, MeasuredAndUnmeasuredTemperaturesDoNotMix)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(false, false, false);
	auto caps = take(part, six, {25});
	caps[3].temperature_known = false;
	try {
		(void)calibrate(caps, {});
		FAIL() << "a mix was calibrated";
	} catch (const calibration_error &e) {
		EXPECT_NE(std::string(e.what()).find("capture 4 (-y) has no temperature"), std::string::npos)
			<< e.what();
	}
}
