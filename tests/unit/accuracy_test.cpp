// SPDX-License-Identifier: MIT
// The live accuracy bound, term by term against values worked out by hand from
// the model in accuracy.hpp (limits 3 %, 15 mg, 10 mg, 0.1 %, 50 mg of which 80 %
// temperature; a uniform limit L has standard uncertainty L/√3). The bounds
// themselves — the 99 % quantile of a sum of uniform terms and a Gaussian — are
// checked against the same quantile computed independently, by inverting the
// characteristic function (Gil-Pelaez: P(|X| ≤ b) = (2/π)∫ sin(bt)/t · φ(t) dt,
// φ(t) = Π sin(L_i t)/(L_i t) · exp(−σ²t²/2), Simpson's rule, 4·10⁵ steps).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tilt/accuracy.hpp"

using namespace tilt;

namespace {

constexpr double k99 = 2.5758293035489004; // Φ⁻¹(0.995)
constexpr double rad_to_deg = 180.0 / std::numbers::pi;
const double sqrt3 = std::sqrt(3.0);

// A bound (degrees) against the independently computed quantile (mrad): never
// below it, above it by at most coverage_bound's grid margin (1 % here).
void expect_quantile(degrees bound, double exact_mrad)
{
	const double mrad = bound.value() / rad_to_deg * 1000.0;
	EXPECT_GE(mrad, exact_mrad);
	EXPECT_LE(mrad, exact_mrad * 1.01);
}

calibration flip_at(std::initializer_list<double> points, bool compensated = true)
{
	calibration c;
	c.steps = step_flip | (compensated && points.size() > 1 ? step_temp_offset : 0u);
	c.reference_temperature = celsius(25);
	for (double p : points)
		c.temperature_points.push_back(celsius(p));
	return c;
}

accuracy_input level(double noise_mg, std::size_t n, double temp = 25.0)
{
	accuracy_input in;
	in.accel = {g_force(0.0), g_force(0.0), g_force(1.0)};
	in.noise_rms = {milli_g(noise_mg), milli_g(noise_mg), milli_g(noise_mg)};
	in.averaged = n;
	in.temperature = celsius(temp);
	return in;
}

accuracy_input pitched(double deg, double noise_mg, std::size_t n)
{
	accuracy_input in = level(noise_mg, n);
	const double r = deg / rad_to_deg;
	in.accel = {g_force(std::sin(r)), g_force(0.0), g_force(std::cos(r))};
	return in;
}

} // namespace

TEST(Accuracy, CoverageFactorDependsOnTheShape)
{
	// A Gaussian term that dominates (a tracked offset of 20 mg σ on x, level):
	// the bound is 2.576 σ of the angle. Uniform terms that dominate: less.
	accuracy_input in = level(0, 1000);
	in.offset_uncertainty[0] = g_force(0.020);
	in.offset_uncertainty[1] = g_force(0.020);
	calibration six;
	six.steps = step_six_position | step_temp_offset | step_linearity;
	six.temperature_points = {celsius(-40), celsius(25), celsius(85)};
	const auto g = estimate_accuracy(six, in);
	EXPECT_EQ(g.coverage, 0.99);
	EXPECT_NEAR(g.coverage_factor, k99, 1e-9);
	EXPECT_NEAR(g.pitch.value(), k99 * 20.0 / 1000.0 * rad_to_deg, 1e-9);
	// One dominant uniform term (a flip without temperature points, below):
	// 50.171 mg over σ = √(1801/3) mg, 2.05.
	const auto u = estimate_accuracy(flip_at({}), level(0, 1000));
	EXPECT_GE(u.coverage_factor, 50.170563 / std::sqrt(1801.0 / 3.0));
	EXPECT_LE(u.coverage_factor, 1.01 * 50.170563 / std::sqrt(1801.0 / 3.0));
}

TEST(Accuracy, UncalibratedLevelTermByTerm)
{
	// Level, 25 °C, one sample (too few to measure noise: the specified 4 mg).
	// x: sensitivity 3 % of 0 g = 0; initial offset 15/√3; nonlinearity 10/√3;
	// cross-axis 0.1 % of z's 1 g = 1 mg → 1/√3; temperature drift 0 (at the
	// datasheet's 25 °C); stress/ageing 10/√3; noise 4/√1.
	// Variance 225/3 + 100/3 + 1/3 + 100/3 + 16 = 142 + 16 = 158 mg².
	const auto e = estimate_accuracy(calibration{}, level(0, 1));
	const auto &x = e.axis[0];
	EXPECT_NEAR(x.sensitivity.value(), 0.0, 1e-12);
	EXPECT_NEAR(x.initial_offset.value(), 15.0 / sqrt3, 1e-12);
	EXPECT_NEAR(x.nonlinearity.value(), 10.0 / sqrt3, 1e-12);
	EXPECT_NEAR(x.cross_axis.value(), 1.0 / sqrt3, 1e-12);
	EXPECT_NEAR(x.temperature_drift.value(), 0.0, 1e-12);
	EXPECT_NEAR(x.other_offset.value(), 10.0 / sqrt3, 1e-12);
	EXPECT_NEAR(x.fit_residual.value(), 0.0, 1e-12);
	EXPECT_NEAR(x.noise.value(), 4.0, 1e-12);
	EXPECT_NEAR(x.combined.value(), std::sqrt(158.0), 1e-9);
	EXPECT_NEAR(x.uniform_limit.value(), 36.0, 1e-9); // 15 + 10 + 1 + 10
	// z reads 1 g: its sensitivity term is 30 mg wide, 30/√3.
	EXPECT_NEAR(e.axis[2].sensitivity.value(), 30.0 / sqrt3, 1e-12);
	// At level pitch moves with x alone (∂θ/∂x = 1 rad/g): σ = √158 mg = 12.570 mrad.
	// The bound is the 99 % quantile of U(15) + U(10) + U(1) + U(10) + N(4) mg:
	// 30.111 mrad = 1.7252° (the GUM's 2.5758 σ would say 32.378, 1.8551°). Roll
	// is the same through y.
	EXPECT_NEAR(e.pitch_sigma.value(), std::sqrt(158.0) / 1000.0 * rad_to_deg, 1e-9);
	expect_quantile(e.pitch, 30.110584);
	EXPECT_NEAR(e.roll.value(), e.pitch.value(), 1e-12);
	EXPECT_NEAR(e.accuracy.value(), e.pitch.value(), 1e-12);
	// Table 1's worst-case sum for the same reading: 15 + 10 + 10 + 24 = 59 mg, 3.4°.
	EXPECT_LT(e.accuracy.value(), 3.3);
}

TEST(Accuracy, ArticleCalibrationAtAmbient)
{
	// Flip + three-point offset compensation, 100 samples of 4 mg, 25 °C, level:
	// nonlinearity 10/√3, cross-axis 1/√3, drift 0 (inside the span), stress/ageing
	// 10/√3, noise 4/√100 = 0.4. Variance 201/3 + 0.16 = 67.16 mg², σ = 8.1951 mg.
	// The quantile of U(10) + U(1) + U(10) + N(0.4): 18.127 mg → 1.0386° (the GUM's
	// 2.5758 σ: 21.109 mg, 1.2095°; Table 1's sum: 22.4 mg, 1.28°).
	const auto e = estimate_accuracy(flip_at({-40, 25, 85}), level(4, 100));
	EXPECT_NEAR(e.axis[0].initial_offset.value(), 0.0, 1e-12);
	EXPECT_NEAR(e.axis[2].sensitivity.value(), 0.0, 1e-12);
	EXPECT_NEAR(e.axis[0].noise.value(), 0.4, 1e-12);
	EXPECT_NEAR(e.axis[0].combined.value(), std::sqrt(67.16), 1e-9);
	expect_quantile(e.accuracy, 18.127382);
	// Linearity removes the 10 mg; the fit's residual (0.5 mg rms) takes its place:
	// variance 101/3 + 0.16 + 0.25.
	auto lin = flip_at({-40, 25, 85});
	lin.steps |= step_linearity;
	lin.residual_rms = milli_g(0.5);
	const auto l = estimate_accuracy(lin, level(4, 100));
	EXPECT_NEAR(l.axis[0].nonlinearity.value(), 0.0, 1e-12);
	EXPECT_NEAR(l.axis[0].fit_residual.value(), 0.5, 1e-12);
	EXPECT_NEAR(l.axis[0].combined.value(), std::sqrt(101.0 / 3.0 + 0.41), 1e-9);
	EXPECT_NEAR(l.axis[0].gaussian.value(), std::sqrt(0.41), 1e-9);
}

TEST(Accuracy, TheFitResidualIsTheOneNearTheReading)
{
	// Residual points per axis: x left 12 mg at ±1 g (where a linearity term fitted
	// within ±30° is extrapolated) and 0.3/0.4 mg at 0 and 0.5 g; z 0.2 mg at 1 g.
	// At level x reads 0 g: within 0.25 g only the 0 g point, 0.3 mg; z reads 1 g:
	// its 1 g point, 0.2 mg; y has no points: residual_rms, 5 mg.
	auto lin = flip_at({-40, 25, 85});
	lin.steps |= step_linearity;
	lin.residual_rms = milli_g(5.0);
	lin.residuals[0] = {{g_force(-1.0), milli_g(12.0)}, {g_force(0.0), milli_g(0.3)},
			    {g_force(0.5), milli_g(0.4)}, {g_force(1.0), milli_g(12.0)}};
	lin.residuals[2] = {{g_force(1.0), milli_g(0.2)}};
	const auto l = estimate_accuracy(lin, level(4, 100));
	EXPECT_NEAR(l.axis[0].fit_residual.value(), 0.3, 1e-12);
	EXPECT_NEAR(l.axis[1].fit_residual.value(), 5.0, 1e-12);
	EXPECT_NEAR(l.axis[2].fit_residual.value(), 0.2, 1e-12);
	// x variance: 101/3 (temperature-free: the 10 mg stress and ageing) + noise
	// 0.16 + residual 0.09.
	EXPECT_NEAR(l.axis[0].combined.value(), std::sqrt(101.0 / 3.0 + 0.25), 1e-9);
	// At x = 0.2 g only the 0 g point is within 0.25 g (the 0.5 g one is 0.3 g
	// away); at 0.25 g both are: rms √((0.09 + 0.16) / 2); at 0.3 g only 0.5 g's.
	EXPECT_NEAR(lin.residual_near(0, g_force(0.2)).value(), 0.3, 1e-12);
	EXPECT_NEAR(lin.residual_near(0, g_force(0.25)).value(), std::sqrt(0.125), 1e-12);
	EXPECT_NEAR(lin.residual_near(0, g_force(0.3)).value(), 0.4, 1e-12);
	// Beyond every window: the nearest point's (x at 1.4 g: the 1 g point).
	EXPECT_NEAR(lin.residual_near(0, g_force(1.4)).value(), 12.0, 1e-12);
	// An axis without points, and one beyond the array: residual_rms.
	EXPECT_NEAR(lin.residual_near(1, g_force(0.0)).value(), 5.0, 1e-12);
	EXPECT_NEAR(lin.residual_near(7, g_force(0.0)).value(), 5.0, 1e-12);
}

TEST(Accuracy, TemperatureDriftFraction)
{
	// One point at 25 °C, no compensation: d / 80, at most 1.
	const auto one = flip_at({25});
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(one, celsius(25)), 0.0);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(one, celsius(65)), 0.5);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(one, celsius(-15)), 0.5);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(one, celsius(125)), 1.0);
	// Three points: 0 inside the span, (105 − 85) / 80 = 0.25 beyond it.
	const auto three = flip_at({-40, 25, 85});
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(three, celsius(60)), 0.0);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(three, celsius(105)), 0.25);
	// Two points: a line leaves at least a quarter.
	const auto two = flip_at({25, 85});
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(two, celsius(50)), 0.25);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(two, celsius(-55)), 1.0);
	// Uncalibrated: from the datasheet's 25 °C.
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(calibration{}, celsius(25)), 0.0);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(calibration{}, celsius(-15)), 0.5);
	// The drift term: flip at 25 °C read at 65 °C, f = 0.5 of 40 mg → 20 mg wide, 20/√3.
	auto hot = level(4, 100, 65);
	EXPECT_NEAR(estimate_accuracy(one, hot).axis[0].temperature_drift.value(), 20.0 / sqrt3, 1e-12);
}

TEST(Accuracy, UnknownTemperatureGetsTheFullDrift)
{
	// A reading without temperature (a capture without temp_c): f = 1 whatever the
	// calibration's points.
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(flip_at({-40, 25, 85}), std::nullopt), 1.0);
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(calibration{}, std::nullopt), 1.0);
	// A calibration made from captures without temp_c has no temperature point: its
	// temperature was never measured, so even a reading at 25 °C is at an unknown
	// distance from it — no 25 °C nobody measured.
	calibration blind = flip_at({});
	EXPECT_DOUBLE_EQ(temperature_drift_fraction(blind, celsius(25)), 1.0);
	const auto b = estimate_accuracy(blind, level(4, 100));
	EXPECT_NEAR(b.axis[0].temperature_drift.value(), 40.0 / sqrt3, 1e-12);
	EXPECT_GT(b.accuracy.value(), estimate_accuracy(flip_at({25}), level(4, 100)).accuracy.value());
	auto in = level(4, 100);
	in.temperature = std::nullopt;
	EXPECT_NEAR(estimate_accuracy(flip_at({25}), in).axis[1].temperature_drift.value(),
		    40.0 / sqrt3, 1e-12);
}

TEST(Accuracy, OneDominantUniformTermIsNotTakenAsGaussian)
{
	// Flip without any temperature point, 1000 samples of no noise: x has
	// nonlinearity 10, cross 1, drift 40, stress/ageing 10 mg, all uniform. k·σ =
	// 2.5758·√(1801/3) = 63.1 mg would exceed even their sum, 61 mg; their sum's
	// own quantile is 50.171 mg (2.8746°).
	const auto e = estimate_accuracy(flip_at({}), level(0, 1000));
	EXPECT_NEAR(e.axis[0].combined.value(), std::sqrt(1801.0 / 3.0), 1e-9);
	expect_quantile(e.pitch, 50.170563);
	EXPECT_LT(e.pitch.value(), 61.0 / 1000.0 * rad_to_deg);
}

TEST(Accuracy, MoreSamplesShrinkTheNoiseTerm)
{
	const auto cal = flip_at({-40, 25, 85});
	EXPECT_NEAR(estimate_accuracy(cal, level(4, 100)).axis[0].noise.value(), 0.4, 1e-12);
	EXPECT_NEAR(estimate_accuracy(cal, level(4, 400)).axis[0].noise.value(), 0.2, 1e-12);
	// Fewer than 10 samples cannot measure the noise: the specified 4 mg, 4/√5.
	EXPECT_NEAR(estimate_accuracy(cal, level(2, 5)).axis[0].noise.value(), 4.0 / std::sqrt(5.0),
		    1e-12);
	// From 10 on the measured value: 2/√10.
	EXPECT_NEAR(estimate_accuracy(cal, level(2, 10)).axis[0].noise.value(), 2.0 / std::sqrt(10.0),
		    1e-12);
	double last = 1e9;
	for (std::size_t n : {10u, 30u, 100u, 1000u, 10000u}) {
		const double a = estimate_accuracy(cal, level(4, n)).accuracy.value();
		EXPECT_LT(a, last) << n;
		last = a;
	}
}

TEST(Accuracy, FartherFromTheCalibrationTemperatureIsLarger)
{
	const auto one = flip_at({25});
	double last = 0.0;
	for (double t : {25.0, 40.0, 65.0, 85.0, 105.0}) {
		const double a = estimate_accuracy(one, level(4, 100, t)).accuracy.value();
		EXPECT_GT(a, last) << t;
		last = a;
	}
	// Inside a three-point span it stays flat, and grows beyond it.
	const auto three = flip_at({-40, 25, 85});
	const double in1 = estimate_accuracy(three, level(4, 100, 0)).accuracy.value();
	const double in2 = estimate_accuracy(three, level(4, 100, 60)).accuracy.value();
	EXPECT_DOUBLE_EQ(in1, in2);
	EXPECT_GT(estimate_accuracy(three, level(4, 100, 105)).accuracy.value(), in2);
}

TEST(Accuracy, GeometryAtThirtyDegreesPitch)
{
	// Flip at 25 °C, read at 25 °C, noise-free; pitch 30°: a = (0.5, 0, 0.866).
	// x: nonlinearity 100/3, cross 0.866² / 3 = 0.25, ageing 100/3 → 66.917 mg²;
	// y: 100/3 + (0.5² + 0.866²)/3 + 100/3 = 67 mg²;
	// z: 100/3 + 0.5²/3 + 100/3 = 66.75 mg².
	// pitch = atan2(x, √(y² + z²)): ∂θ/∂x = cos 30°, ∂θ/∂z = −sin 30°:
	//   σ² = 0.75·66.917 + 0.25·66.75 = 66.875 mg²;
	// roll = atan2(y, z): ∂φ/∂y = z/(y² + z²) = 1/cos 30°: σ² = 67/0.75 = 89.333 mg².
	// Bounds: roll the quantile of y's U(10), U(0.5), U(0.866), U(10), each over
	// cos 30°: 20.883 mrad; pitch that of x's U(10), U(0.866), U(10) times cos 30°
	// and z's U(10), U(0.5), U(10) times sin 30°: 19.615 mrad.
	const auto e = estimate_accuracy(flip_at({25}), pitched(30, 0, 1000));
	EXPECT_NEAR(e.pitch_sigma.value(), std::sqrt(66.875) / 1000.0 * rad_to_deg, 1e-7);
	EXPECT_NEAR(e.roll_sigma.value(), std::sqrt(67.0 / 0.75) / 1000.0 * rad_to_deg, 1e-7);
	expect_quantile(e.roll, 20.882928);
	expect_quantile(e.pitch, 19.614827);
	EXPECT_NEAR(e.accuracy.value(), e.roll.value(), 1e-12);
	// Uncalibrated the sensitivity grows with the reading: 3 % of 0.5 g on x.
	EXPECT_NEAR(estimate_accuracy(calibration{}, pitched(30, 0, 1000)).axis[0].sensitivity.value(),
		    15.0 / sqrt3, 1e-9);
	// A 2-axis part: z = √(1 − x² − y²) follows x, so pitch = asin(x) and
	// ∂θ/∂x = 1/cos 30°: σ = √66.917 / 0.866 mg (z carries no uncertainty of its own).
	auto two = pitched(30, 0, 1000);
	two.accel_axes = 2;
	const auto t = estimate_accuracy(flip_at({25}), two);
	const double ux2 = 100.0 / 3.0 + 0.75 / 3.0 + 100.0 / 3.0;
	EXPECT_NEAR(t.pitch_sigma.value(), std::sqrt(ux2) / std::cos(30.0 / rad_to_deg) / 1000.0 * rad_to_deg,
		    1e-7);
	EXPECT_NEAR(t.axis[2].combined.value(), 0.0, 1e-12);
}

TEST(Accuracy, MountMatrixTurnsTheAxes)
{
	// Mounted with sensor x along vehicle y: the sensor's x uncertainty becomes
	// the roll's. Give x alone a larger (tracked) offset uncertainty of 20 mg.
	accuracy_input in = level(0, 1000);
	in.mount = {{{0.0, 1.0, 0.0}, {1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}};
	in.offset_uncertainty[0] = g_force(0.020);
	const auto e = estimate_accuracy(flip_at({25}), in);
	EXPECT_GT(e.roll_sigma.value(), e.pitch_sigma.value());
	// y (now pitch): 10/√3, cross 1/√3, ageing 10/√3 → 201/3 mg²;
	// x (now roll): 10/√3, cross 1/√3, tracked 20 → 101/3 + 400 mg².
	EXPECT_NEAR(e.pitch_sigma.value(), std::sqrt(201.0 / 3.0) / 1000.0 * rad_to_deg, 1e-9);
	EXPECT_NEAR(e.roll_sigma.value(), std::sqrt(101.0 / 3.0 + 400.0) / 1000.0 * rad_to_deg, 1e-9);
}

TEST(Accuracy, TrackedOffsetReplacesStressAndAgeing)
{
	accuracy_input in = level(4, 100);
	in.offset_uncertainty[0] = g_force(0.002);
	const auto e = estimate_accuracy(flip_at({-40, 25, 85}), in);
	EXPECT_NEAR(e.axis[0].other_offset.value(), 2.0, 1e-12);
	EXPECT_NEAR(e.axis[1].other_offset.value(), 10.0 / sqrt3, 1e-12); // y not tracked
	// x: 10/√3, 1/√3 uniform; 2 mg and 0.4 mg Gaussian.
	EXPECT_NEAR(e.axis[0].combined.value(), std::sqrt(101.0 / 3.0 + 4.0 + 0.16), 1e-9);
	EXPECT_NEAR(e.axis[0].gaussian.value(), std::sqrt(4.16), 1e-9);
	EXPECT_NEAR(e.axis[0].uniform_limit.value(), 11.0, 1e-9);
}

TEST(Accuracy, UnidentifiedPartDoesNotTrustItsCalibration)
{
	// The calibration might be another part's: each term it would remove has
	// the variance of the difference of two parts, 2·L²/3: 15·√2/√3 for the
	// offset, 30·√2/√3 for z's gain at 1 g. Stress and ageing stay 10/√3.
	accuracy_input in = level(4, 100);
	in.part_identified = false;
	const auto e = estimate_accuracy(flip_at({-40, 25, 85}), in);
	EXPECT_NEAR(e.axis[0].initial_offset.value(), 15.0 * std::sqrt(2.0) / sqrt3, 1e-12);
	EXPECT_NEAR(e.axis[2].sensitivity.value(), 30.0 * std::sqrt(2.0) / sqrt3, 1e-12);
	EXPECT_NEAR(e.axis[0].other_offset.value(), 10.0 / sqrt3, 1e-12);
	// A flip never removed the nonlinearity: this part's own 10 mg, no √2.
	EXPECT_NEAR(e.axis[0].nonlinearity.value(), 10.0 / sqrt3, 1e-12);
	// It claimed the temperature compensation: the drift from 25 °C, read at
	// 105 °C, f = 1 (80/80), 40 mg → 40·√2/√3.
	auto hot = in;
	hot.temperature = celsius(105);
	EXPECT_NEAR(estimate_accuracy(flip_at({-40, 25, 85}), hot).axis[0].temperature_drift.value(),
		    40.0 * std::sqrt(2.0) / sqrt3, 1e-12);
	EXPECT_GT(e.accuracy.value(), estimate_accuracy(calibration{}, level(4, 100)).accuracy.value());
	// Uncalibrated, identity changes nothing: there is no correction to distrust.
	auto u = level(4, 100);
	u.part_identified = false;
	EXPECT_DOUBLE_EQ(estimate_accuracy(calibration{}, u).accuracy.value(),
			 estimate_accuracy(calibration{}, level(4, 100)).accuracy.value());
}

TEST(Accuracy, SaturatedGeometryIsNinetyDegrees)
{
	accuracy_input in = level(4, 100);
	in.accel = {g_force(1.0), g_force(0.0), g_force(0.0)}; // pitch 90°: roll undefined
	EXPECT_EQ(estimate_accuracy(calibration{}, in).accuracy.value(), 90.0);
	in.accel = {g_force(0.0), g_force(0.0), g_force(0.0)}; // free fall
	EXPECT_EQ(estimate_accuracy(calibration{}, in).accuracy.value(), 90.0);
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
}
