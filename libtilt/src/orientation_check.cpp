// SPDX-License-Identifier: MIT
#include "tilt/orientation_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace tilt {

namespace {

// The even nonlinearity shape of part_model.cpp peaks at u² = 1/2 with 4/3 of its
// value at ±0.5 g; the odd one stays below 1.03 of it.
constexpr double nonlinearity_peak = 4.0 / 3.0;
constexpr double noise_k = 6.0;
constexpr char axis_name[] = {'x', 'y', 'z'};

std::string fmt_g(double v)
{
	char buf[48];
	std::snprintf(buf, sizeof buf, "%+.3f", v);
	return buf;
}

std::string fmt_mg(double g)
{
	char buf[48];
	std::snprintf(buf, sizeof buf, "%.1f", 1000.0 * g);
	return buf;
}

} // namespace

g_force orientation_tolerance(const capture_result &c, std::size_t axis, const error_model &limits)
{
	const auto e = c.where.expected();
	double others = 0.0;
	for (std::size_t j = 0; j < 3; ++j)
		if (j != axis)
			others += std::fabs(e[j].value());
	const double sigma = std::max(to_g(limits.noise_rms).value(),
				      to_g(c.noise_rms[axis]).value());
	const double n = static_cast<double>(std::max<std::size_t>(c.samples, 1));
	return to_g(limits.initial_offset) + to_g(limits.offset_variation) +
	       g_force(limits.sensitivity * std::fabs(e[axis].value())) +
	       to_g(limits.nonlinearity) * nonlinearity_peak +
	       g_force(std::fabs(limits.cross_axis) * others) + g_force(noise_k * sigma / std::sqrt(n));
}

void check_orientation(const capture_result &c, unsigned axes, const error_model &limits)
{
	const auto e = c.where.expected();
	const unsigned n = std::min(axes, 3u);
	for (unsigned i = 0; i < n; ++i) {
		const double m = c.mean[i].value();
		if (!std::isfinite(m))
			throw implausible_capture_error("the capture at " + to_string(c.where) +
							" holds no valid mean on axis " + axis_name[i]);
		const double off = m - e[i].value();
		const double tol = orientation_tolerance(c, i, limits).value();
		if (std::fabs(off) > tol)
			throw implausible_capture_error(
				"the capture at " + to_string(c.where) + " reads " + fmt_g(m) +
				" g on axis " + axis_name[i] + " where " + fmt_g(e[i].value()) +
				" g is expected: " + fmt_mg(std::fabs(off)) +
				" mg off, more than the " + fmt_mg(tol) +
				" mg a part within its specification can be: the part was not held in "
				"that position");
	}
}

} // namespace tilt
