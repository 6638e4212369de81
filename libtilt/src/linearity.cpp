// SPDX-License-Identifier: MIT
#include "tilt/linearity.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "least_squares.hpp"
#include "tilt/error.hpp"

namespace tilt {

linearity_fit fit_linearity(std::span<const linearity_point> points)
{
	std::vector<double> distinct;
	bool has_angle = false;
	for (const auto &p : points) {
		const double e = p.expected.value();
		if (std::fabs(e) > 0.05 && std::fabs(e) < 0.95)
			has_angle = true;
		if (std::none_of(distinct.begin(), distinct.end(),
				 [e](double d) { return std::fabs(d - e) < 1e-3; }))
			distinct.push_back(e);
	}
	if (distinct.size() < 4 || !has_angle)
		throw calibration_error("linearity fit needs captures at 4 or more different "
					"angles, at least one between 3° and 72° (e.g. angle:30 for x, "
					"roll:30 for y); "
					"have " + std::to_string(distinct.size()) + " distinct");

	detail::least_squares<4> ls;
	double before = 0.0;
	for (const auto &p : points) {
		const double a = p.measured.value();
		const double r = a - p.expected.value();
		ls.add({1.0, a, a * a, a * a * a}, {r});
		before += r * r;
	}
	const auto beta = ls.solve(1e8);
	if (!beta)
		throw calibration_error("linearity fit is ill-conditioned: spread the angle "
					"captures over the range (e.g. 0, ±30, ±60, ±90°)");
	linearity_fit f;
	f.k0 = (*beta)[0][0];
	f.k1 = (*beta)[0][1];
	f.k2 = (*beta)[0][2];
	f.k3 = (*beta)[0][3];
	double after = 0.0;
	for (const auto &p : points) {
		const double a = p.measured.value();
		const double r = a - p.expected.value() - (((f.k3 * a + f.k2) * a + f.k1) * a + f.k0);
		after += r * r;
	}
	const double n = static_cast<double>(points.size());
	f.rms_before = milli_g(1000.0 * std::sqrt(before / n));
	f.rms_after = milli_g(1000.0 * std::sqrt(after / n));
	return f;
}

void store_linearity(const linearity_fit &fit, axis ax, calibration &cal)
{
	// Wanted: out = −k0 + (1 − k1)·a − k2·a² − k3·a³ of today's corrected a.
	// apply() can give a_lin = s·a + β (scale and shift of the axis) followed by
	// a_lin − K2·a_lin² − K3·a_lin³. Matching the powers of a:
	//   K3 = k3 / s³,  K2 = (k2 − 3·K3·s²·β) / s²,
	//   s = 1 − k1 + 2·K2·s·β + 3·K3·s·β²,  β = −k0 + K2·β² + K3·β³,
	// solved by fixed-point iteration from s = 1 − k1, β = −k0 (the coupling
	// terms are products of small coefficients, so it converges at once).
	double s = 1.0 - fit.k1;
	double beta = -fit.k0;
	double K2 = 0.0;
	double K3 = 0.0;
	for (int i = 0; i < 50; ++i) {
		K3 = fit.k3 / (s * s * s);
		K2 = (fit.k2 - 3.0 * K3 * s * s * beta) / (s * s);
		s = 1.0 - fit.k1 + 2.0 * K2 * s * beta + 3.0 * K3 * s * beta * beta;
		beta = -fit.k0 + K2 * beta * beta + K3 * beta * beta * beta;
	}
	if (!(s > 0.5 && s < 2.0) || !(std::fabs(beta) < 0.2))
		throw calibration_error("linearity fit implies a gain error of " +
					std::to_string(fit.k1 * 100.0) + " % and an offset of " +
					std::to_string(fit.k0 * 1000.0) +
					" mg: redo the offset/gain calibration first");
	bool diagonal = true;
	for (std::size_t j = 0; j < 3; ++j)
		if (j != ax && (cal.cross_axis[ax][j] != 0.0 || cal.cross_axis[j][ax] != 0.0))
			diagonal = false;
	if (diagonal) {
		auto &g = cal.axis[ax].gain;
		g = {g.a / s, g.b / s, g.c / s};
	} else {
		for (auto &c : cal.cross_axis[ax])
			c *= s;
	}
	// Shift only this axis' output by β: a = C·G⁻¹·(raw − o), so the offsets move
	// by δo = −G·C⁻¹·β·e_ax (at the reference temperature's gains).
	const auto ci = detail::inverse3(cal.cross_axis, 1e-9);
	if (!ci)
		throw calibration_error("linearity: the cross-axis matrix is singular");
	for (std::size_t j = 0; j < 3; ++j)
		cal.axis[j].offset.c -= cal.axis[j].gain.c * (*ci)[j][ax] * beta;
	cal.axis[ax].k2 = K2;
	cal.axis[ax].k3 = K3;
}

} // namespace tilt
