// SPDX-License-Identifier: MIT
#include "tilt/calibration.hpp"

#include <cmath>
#include <sstream>

#include "tilt/error.hpp"

namespace tilt {

milli_g calibration::residual_near(unsigned i, g_force a) const
{
	if (i >= residuals.size() || residuals[i].empty())
		return residual_rms;
	double sq = 0.0, nearest = 0.0, best = HUGE_VAL;
	std::size_t n = 0;
	for (const auto &p : residuals[i]) {
		const double d = std::fabs(p.expected.value() - a.value());
		if (d <= residual_window.value()) {
			sq += p.rms.value() * p.rms.value();
			++n;
		}
		if (d < best) {
			best = d;
			nearest = p.rms.value();
		}
	}
	return milli_g(n ? std::sqrt(sq / static_cast<double>(n)) : nearest);
}

std::array<g_force, 3> calibration::apply(const std::array<g_force, 3> &raw, celsius t) const
{
	const double dt = t.value() - reference_temperature.value();
	const unsigned n = accel_axes < 3 ? accel_axes : 3;
	std::array<double, 3> u{};
	for (unsigned i = 0; i < n; ++i)
		u[i] = (raw[i].value() - axis[i].offset(dt)) / axis[i].gain(dt);

	std::array<g_force, 3> out{};
	for (unsigned i = 0; i < n; ++i) {
		double a = 0.0;
		for (unsigned j = 0; j < n; ++j)
			a += cross_axis[i][j] * u[j];
		const auto &ax = axis[i];
		a -= (ax.k2 + ax.k3 * a) * a * a;
		out[i] = g_force(a);
	}
	return out;
}

namespace {
struct step_name {
	calibration_step step;
	const char *name;
};
constexpr step_name step_names[] = {
	{step_zero, "zero"},
	{step_flip, "flip"},
	{step_temp_offset, "temp-offset"},
	{step_temp_gain, "temp-gain"},
	{step_six_position, "six-position"},
	{step_linearity, "linearity"},
};
} // namespace

std::string steps_to_string(std::uint32_t steps)
{
	if (steps == 0)
		return "uncalibrated";
	std::string s;
	for (const auto &sn : step_names) {
		if (steps & sn.step) {
			if (!s.empty())
				s += '+';
			s += sn.name;
		}
	}
	return s;
}

std::uint32_t steps_from_string(const std::string &names)
{
	if (names == "uncalibrated" || names.empty())
		return 0;
	std::uint32_t steps = 0;
	std::istringstream in(names);
	std::string tok;
	while (std::getline(in, tok, '+')) {
		bool found = false;
		for (const auto &sn : step_names) {
			if (tok == sn.name) {
				steps |= sn.step;
				found = true;
			}
		}
		if (!found)
			throw calibration_error("unknown calibration step '" + tok +
						"' (known: zero, flip, temp-offset, temp-gain, "
						"six-position, linearity)");
	}
	return steps;
}

} // namespace tilt
