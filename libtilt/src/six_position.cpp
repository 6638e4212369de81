// SPDX-License-Identifier: MIT
#include "tilt/six_position.hpp"

#include <cmath>
#include <string>

#include "least_squares.hpp"
#include "tilt/error.hpp"

namespace tilt {


six_position_fit fit_six_position(std::span<const orientation_mean> captures)
{
	if (captures.size() < 4)
		throw calibration_error("six-position calibration needs at least 4 orientations "
					"(normally +x, -x, +y, -y, +z, -z); have " +
					std::to_string(captures.size()));
	detail::least_squares<4, 3> ls;
	for (const auto &c : captures)
		ls.add({c.raw[0].value(), c.raw[1].value(), c.raw[2].value(), 1.0},
		       {c.expected[0].value(), c.expected[1].value(), c.expected[2].value()});
	// The six positions give a condition near 3; 1e6 still leaves six digits
	// for the coefficients but refuses orientations that do not span the axes.
	const auto beta = ls.solve(1e6);
	if (!beta)
		throw calibration_error("six-position fit is ill-conditioned: the orientations do "
					"not span all three axes (capture +x, -x, +y, -y, +z and "
					"-z)");
	six_position_fit f;
	f.condition = ls.condition();
	f.w = *beta;

	// A_true = M·raw + t and apply() computes C·G⁻¹·(raw − o), so M = C·G⁻¹ and
	// o = −M⁻¹·t. Choosing the unit diagonal for C puts the scale into the gain:
	// g_j = 1 / M_jj, C_ij = M_ij · g_j.
	matrix3 m{};
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j)
			m[i][j] = f.w[i][j];
	const auto inv = detail::inverse3(m, 1e-9);
	if (!inv)
		throw calibration_error("six-position fit: the fitted matrix is singular");
	const matrix3 &mi = *inv;
	for (std::size_t j = 0; j < 3; ++j) {
		if (!(m[j][j] > 0.1))
			throw calibration_error("six-position fit gives axis " +
						std::string(1, static_cast<char>('x' + j)) +
						" no positive sensitivity; check the orientations");
		f.gain[j] = 1.0 / m[j][j];
		double o = 0.0;
		for (std::size_t k = 0; k < 3; ++k)
			o -= mi[j][k] * f.w[k][3];
		f.offset[j] = g_force(o);
	}
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j)
			f.cross_axis[i][j] = i == j ? 1.0 : m[i][j] * f.gain[j];

	double sq = 0.0;
	for (const auto &c : captures)
		for (std::size_t i = 0; i < 3; ++i) {
			double a = f.w[i][3];
			for (std::size_t j = 0; j < 3; ++j)
				a += f.w[i][j] * c.raw[j].value();
			const double r = a - c.expected[i].value();
			sq += r * r;
		}
	f.residual_rms = milli_g(1000.0 * std::sqrt(sq / static_cast<double>(3 * captures.size())));
	return f;
}

void store_six_position(const six_position_fit &fit, calibration &cal)
{
	for (std::size_t i = 0; i < 3; ++i) {
		cal.axis[i].offset.c = fit.offset[i].value();
		cal.axis[i].gain.c = fit.gain[i];
	}
	cal.cross_axis = fit.cross_axis;
}

} // namespace tilt
