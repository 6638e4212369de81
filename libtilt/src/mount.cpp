// SPDX-License-Identifier: MIT
#include "tilt/mount.hpp"

#include <cmath>
#include <cstdio>
#include <charconv>
#include <string>

#include "tilt/error.hpp"

namespace tilt {

namespace {

double det3(const matrix3 &m)
{
	return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
	       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
	       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

[[noreturn]] void bad(std::string_view text, const std::string &why)
{
	throw error("mount matrix '" + std::string(text) + "': " + why +
		    " (expected 'a, b, c; d, e, f; g, h, i', a rotation, e.g. "
		    "'1, 0, 0; 0, 1, 0; 0, 0, 1')");
}

} // namespace

matrix3 parse_mount_matrix(std::string_view text)
{
	matrix3 m{};
	const std::string s(text);
	const char *p = s.c_str();
	for (std::size_t i = 0; i < 3; ++i) {
		for (std::size_t j = 0; j < 3; ++j) {
			while (*p == ' ' || *p == '\t')
				++p;
			// from_chars: independent of the locale (a decimal comma).
			double v = 0.0;
			const auto [end, ec] = std::from_chars(p, s.data() + s.size(), v);
			if (ec != std::errc() || end == p)
				bad(text, "element " + std::to_string(3 * i + j + 1) + " is not a number");
			if (!std::isfinite(v))
				bad(text, "element " + std::to_string(3 * i + j + 1) + " is not finite");
			m[i][j] = v;
			p = end;
			while (*p == ' ' || *p == '\t')
				++p;
			const char want = j < 2 ? ',' : (i < 2 ? ';' : '\0');
			if (want == '\0') {
				while (*p == '\n' || *p == '\r')
					++p;
				if (*p != '\0')
					bad(text, "trailing text after nine elements");
			} else if (*p != want) {
				bad(text, std::string("expected '") + want + "' after element " +
						  std::to_string(3 * i + j + 1));
			} else {
				++p;
			}
		}
	}
	if (!is_rotation(m))
		bad(text, "not a rotation (rows must be orthonormal, determinant +1)");
	return m;
}

std::string format_mount_matrix(const matrix3 &m)
{
	std::string s;
	char buf[32];
	for (std::size_t i = 0; i < 3; ++i) {
		for (std::size_t j = 0; j < 3; ++j) {
			std::snprintf(buf, sizeof buf, "%.6g", m[i][j] == 0.0 ? 0.0 : m[i][j]);
			s += buf;
			if (j < 2)
				s += ", ";
		}
		if (i < 2)
			s += "; ";
	}
	return s;
}

bool is_rotation(const matrix3 &m, double tolerance)
{
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j) {
			double d = 0.0;
			for (std::size_t k = 0; k < 3; ++k)
				d += m[i][k] * m[j][k];
			if (std::fabs(d - (i == j ? 1.0 : 0.0)) > tolerance)
				return false;
		}
	return det3(m) > 0.0;
}

std::array<g_force, 3> to_vehicle(const matrix3 &m, const std::array<g_force, 3> &a)
{
	std::array<g_force, 3> v{};
	for (std::size_t i = 0; i < 3; ++i)
		v[i] = g_force(m[i][0] * a[0].value() + m[i][1] * a[1].value() + m[i][2] * a[2].value());
	return v;
}

matrix3 multiply(const matrix3 &a, const matrix3 &b)
{
	matrix3 r{};
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j)
			for (std::size_t k = 0; k < 3; ++k)
				r[i][j] += a[i][k] * b[k][j];
	return r;
}

matrix3 transpose(const matrix3 &m)
{
	matrix3 r{};
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j)
			r[i][j] = m[j][i];
	return r;
}

matrix3 rotation_about(axis ax, degrees angle)
{
	const double t = to_rad(angle).value();
	const double c = std::cos(t);
	const double s = std::sin(t);
	switch (ax) {
	case axis_x:
		return {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
	case axis_y:
		return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
	case axis_z:
		break;
	}
	return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}

} // namespace tilt
