// SPDX-License-Identifier: MIT
#include "tilt/temperature.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "least_squares.hpp"
#include "tilt/error.hpp"

namespace tilt {

namespace {

std::string fmt_t(double t)
{
	char buf[32];
	std::snprintf(buf, sizeof buf, "%.1f °C", t);
	return buf;
}

// A·s² + B·s + C with s = dT − d0, re-expanded in dT.
quadratic shift(double A, double B, double C, double d0)
{
	return {A, B - 2.0 * A * d0, A * d0 * d0 - B * d0 + C};
}

} // namespace

temperature_fit fit_temperature(std::span<const temperature_point> points, celsius reference,
				celsius min_separation)
{
	if (points.empty())
		throw calibration_error("temperature compensation needs at least one temperature point");
	std::vector<temperature_point> p(points.begin(), points.end());
	std::sort(p.begin(), p.end(), [](auto &a, auto &b) { return a.t < b.t; });
	for (std::size_t i = 1; i < p.size(); ++i)
		if (p[i].t.value() - p[i - 1].t.value() < min_separation.value())
			throw calibration_error("temperature points " + fmt_t(p[i - 1].t.value()) +
						" and " + fmt_t(p[i].t.value()) +
						" are too close to separate a drift; use points at "
						"least " + fmt_t(min_separation.value()) + " apart");

	const double ref = reference.value();
	std::size_t amb = 0;
	for (std::size_t i = 1; i < p.size(); ++i)
		if (std::fabs(p[i].t.value() - ref) < std::fabs(p[amb].t.value() - ref))
			amb = i;

	temperature_fit f;
	f.reference = reference;
	f.points = static_cast<unsigned>(p.size());
	f.ambient = f.hot = f.cold = p[amb].t;
	const double ta = p[amb].t.value();
	const double d0 = ta - ref;

	if (p.size() == 1) {
		f.dn0 = p[0].value;
		f.poly = {0.0, 0.0, p[0].value};
		return f;
	}

	// Hot: the other point of highest temperature; cold: the remaining extreme.
	const std::size_t hot = amb == p.size() - 1 ? 0 : p.size() - 1;
	std::size_t cold = hot;
	if (p.size() >= 3) {
		cold = 0;
		while (cold == amb || cold == hot)
			++cold;
		// The point farthest from both is the most informative for the curvature.
		for (std::size_t i = 0; i < p.size(); ++i)
			if (i != amb && i != hot &&
			    std::fabs(p[i].t.value() - ta) > std::fabs(p[cold].t.value() - ta))
				cold = i;
	}
	f.hot = p[hot].t;
	f.cold = p[cold].t;
	const double th = p[hot].t.value() - ta;
	const double tc = p[cold].t.value() - ta;

	if (p.size() <= 3) {
		f.dn0 = p[amb].value;
		f.dn_p = p[hot].value - f.dn0;
		f.slope = f.dn_p / th;
		double A = 0.0;
		if (p.size() == 3) {
			f.dn2 = p[cold].value - f.dn0 - f.slope * tc;
			// Parabola through (tc, ΔN2), (0, 0), (th, 0): A·s·(s − th).
			A = f.dn2 / (tc * (tc - th));
		}
		f.poly = shift(A, f.slope - A * th, f.dn0, d0);
		return f;
	}

	detail::least_squares<3> ls;
	for (const auto &q : p) {
		const double s = q.t.value() - ta;
		ls.add({s * s, s, 1.0}, {q.value});
	}
	const auto beta = ls.solve();
	if (!beta)
		throw calibration_error("temperature compensation: the points do not determine a "
					"second-order drift (ill-conditioned)");
	const double A = (*beta)[0][0];
	const double B = (*beta)[0][1];
	const double C = (*beta)[0][2];
	f.poly = shift(A, B, C, d0);
	f.dn0 = C;
	f.dn_p = A * th * th + B * th;
	f.slope = f.dn_p / th;
	f.dn2 = A * tc * tc + B * tc - f.slope * tc;
	return f;
}

} // namespace tilt
