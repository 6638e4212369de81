// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "synthetic_part.hpp"
#include "tilt/error.hpp"
#include "tilt/flip.hpp"
#include "tilt/linearity.hpp"

using namespace tilt;

namespace {

// A flip-calibrated 1-axis view of a part with a cubic nonlinearity on x.
struct fixture {
	test::synthetic_part part;
	calibration cal;

	fixture()
	{
		part.truth = test::awkward_truth(false, true, false);
		const auto up = part.raw(position{position::kind::x_up}.expected(), celsius(25));
		const auto dn = part.raw(position{position::kind::x_down}.expected(), celsius(25));
		const auto f = flip_fit(up[0], dn[0]);
		cal.axis[0].offset.c = f.offset.value();
		cal.axis[0].gain.c = f.gain;
	}

	double corrected(double deg) const
	{
		const position p{position::kind::angle, degrees(deg)};
		return cal.apply(part.raw(p.expected(), celsius(25)), celsius(25))[0].value();
	}

	std::vector<linearity_point> points(std::initializer_list<double> degs) const
	{
		std::vector<linearity_point> pts;
		for (double d : degs)
			pts.push_back({g_force(corrected(d)), g_force(std::sin(d * std::numbers::pi / 180))});
		return pts;
	}
};

double worst_error_mg(const fixture &f)
{
	double worst = 0.0;
	for (double d = -90; d <= 90; d += 2.5)
		worst = std::max(worst, std::fabs(f.corrected(d) - std::sin(d * std::numbers::pi / 180)));
	return worst * 1000.0;
}

} // namespace

TEST(Linearity, FitRemovesTheNonlinearityAFlipLeaves)
{
	fixture f;
	const double before = worst_error_mg(f);
	// k3 = 0.012 bends the curve by several mg between the flip points.
	EXPECT_GT(before, 2.0);
	const auto fit = fit_linearity(f.points({-90, -60, -30, -15, 0, 15, 30, 60, 90}));
	EXPECT_GT(fit.rms_before.value(), 1.0);
	EXPECT_LT(fit.rms_after.value(), 1e-6);
	store_linearity(fit, axis_x, f.cal);
	EXPECT_LT(worst_error_mg(f), 1e-6);
	// The fold into the gain keeps the identity cross-axis of a flip calibration.
	EXPECT_EQ(f.cal.cross_axis, identity3);
}

TEST(Linearity, WithoutTheLinearTermTheCorrectionIsWorse)
{
	// Why k1 is in the model: a k2/k3-only fit of the same points leaves mg.
	fixture f;
	const auto pts = f.points({-90, -60, -30, 0, 30, 60, 90});
	double best = 1e9;
	// Least squares with k1 fixed at 0, solved in closed form (2×2 normal equations).
	double s22 = 0, s23 = 0, s33 = 0, b2 = 0, b3 = 0;
	for (const auto &p : pts) {
		const double a = p.measured.value();
		const double r = a - p.expected.value();
		s22 += a * a * a * a;
		s23 += a * a * a * a * a;
		s33 += a * a * a * a * a * a;
		b2 += a * a * r;
		b3 += a * a * a * r;
	}
	const double det = s22 * s33 - s23 * s23;
	const double k2 = (b2 * s33 - b3 * s23) / det;
	const double k3 = (s22 * b3 - s23 * b2) / det;
	double worst2 = 0.0;
	for (const auto &p : pts) {
		const double a = p.measured.value();
		worst2 = std::max(worst2, std::fabs(a - (k2 + k3 * a) * a * a - p.expected.value()));
	}
	best = worst2 * 1000.0;
	const auto fit = fit_linearity(pts);
	EXPECT_GT(best, 0.5);
	EXPECT_LT(fit.rms_after.value(), 1e-6);
}

TEST(Linearity, MovesTheScaleIntoTheCrossAxisRowWhenItIsNotDiagonal)
{
	calibration cal;
	cal.cross_axis[0][1] = 0.01;
	linearity_fit fit;
	fit.k1 = 0.02;
	fit.k3 = 0.01;
	store_linearity(fit, axis_x, cal);
	EXPECT_NEAR(cal.cross_axis[0][0], 0.98, 1e-15);
	EXPECT_NEAR(cal.cross_axis[0][1], 0.0098, 1e-15);
	EXPECT_EQ(cal.axis[0].gain.c, 1.0);
	EXPECT_NEAR(cal.axis[0].k3, 0.01 / (0.98 * 0.98 * 0.98), 1e-15);
	// The corrected value is e = (1 − k1)·a − k3·a³ for a = 0.5.
	const auto out = cal.apply({g_force(0.5), g_force(0.0), g_force(1.0)}, celsius(25));
	EXPECT_NEAR(out[0].value(), 0.98 * 0.5 - 0.01 * 0.125, 1e-15);
}

TEST(Linearity, NeedsAngleCaptures)
{
	const std::vector<linearity_point> flip_only{{g_force(1), g_force(1)},
						     {g_force(-1), g_force(-1)},
						     {g_force(0.001), g_force(0)}};
	EXPECT_THROW((void)fit_linearity(flip_only), calibration_error);
	const std::vector<linearity_point> two{{g_force(1), g_force(1)}, {g_force(0.5), g_force(0.5)}};
	EXPECT_THROW((void)fit_linearity(two), calibration_error);
}
