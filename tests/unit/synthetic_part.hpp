// SPDX-License-Identifier: MIT
// A synthetic part for the calibration tests: its true coefficients are a
// tilt::calibration, and what it reads is the exact inverse of apply(), so a
// fit that works must recover them (up to the noise added).
#pragma once

#include <array>
#include <cmath>
#include <random>

#include "tilt/calibration.hpp"
#include "tilt/capture.hpp"
#include "tilt/sample.hpp"

namespace tilt::test {

inline std::array<double, 3> solve3(const matrix3 &m, const std::array<double, 3> &b)
{
	const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
			   m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
			   m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
	std::array<double, 3> x{};
	for (std::size_t c = 0; c < 3; ++c) {
		matrix3 t = m;
		for (std::size_t r = 0; r < 3; ++r)
			t[r][c] = b[r];
		x[c] = (t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1]) -
			t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0]) +
			t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0])) /
		       det;
	}
	return x;
}

struct synthetic_part {
	calibration truth;
	double noise_rms = 0.0; // g per sample
	std::mt19937_64 rng{12345};

	// The noiseless reading for the true specific force e at temperature t.
	[[nodiscard]] std::array<g_force, 3> raw(const std::array<g_force, 3> &e, celsius t) const
	{
		const unsigned n = truth.accel_axes;
		std::array<double, 3> a{};
		for (unsigned i = 0; i < n; ++i) {
			// Invert a − (k2·a² + k3·a³) = e by Newton.
			const auto &ax = truth.axis[i];
			double x = e[i].value();
			for (int k = 0; k < 50; ++k) {
				const double f = x - (ax.k2 + ax.k3 * x) * x * x - e[i].value();
				const double df = 1.0 - 2.0 * ax.k2 * x - 3.0 * ax.k3 * x * x;
				x -= f / df;
			}
			a[i] = x;
		}
		matrix3 c = truth.cross_axis;
		if (n < 3)
			c = identity3;
		const auto u = solve3(c, a);
		const double dt = t.value() - truth.reference_temperature.value();
		std::array<g_force, 3> r{};
		for (unsigned i = 0; i < n; ++i)
			r[i] = g_force(truth.axis[i].offset(dt) + truth.axis[i].gain(dt) * u[i]);
		return r;
	}

	// One noisy sample at rest in position p.
	sample read(const position &p, celsius t, std::chrono::nanoseconds time = {})
	{
		std::normal_distribution<double> noise(0.0, noise_rms);
		sample s;
		s.time = time;
		s.accel_axes = truth.accel_axes;
		s.temperature = t;
		s.accel = raw(p.expected(), t);
		for (unsigned i = 0; i < truth.accel_axes; ++i)
			s.accel[i] += g_force(noise_rms > 0.0 ? noise(rng) : 0.0);
		return s;
	}

	// A capture of n samples as orientation_capture would reduce it: the exact mean
	// plus the noise of an n-sample mean.
	capture_result capture(const position &p, celsius t, std::size_t n = 1000)
	{
		std::normal_distribution<double> noise(0.0, noise_rms / std::sqrt(static_cast<double>(n)));
		capture_result c;
		c.where = p;
		c.accel_axes = truth.accel_axes;
		c.temperature = t;
		c.samples = n;
		c.mean = raw(p.expected(), t);
		for (unsigned i = 0; i < truth.accel_axes; ++i) {
			if (noise_rms > 0.0)
				c.mean[i] += g_force(noise(rng));
			c.noise_rms[i] = milli_g(noise_rms * 1000.0);
		}
		return c;
	}
};

// A 3-axis part with everything the calibration can model.
inline calibration awkward_truth(bool cross = true, bool nonlinear = true, bool tempco = true)
{
	calibration t;
	t.accel_axes = 3;
	t.reference_temperature = celsius(25.0);
	const double off[] = {0.015, -0.012, 0.030};
	const double gain[] = {1.030, 0.975, 1.012};
	for (std::size_t i = 0; i < 3; ++i) {
		t.axis[i].offset = {tempco ? 2.0e-6 * static_cast<double>(i + 1) : 0.0,
				    tempco ? -1.5e-4 : 0.0, off[i]};
		t.axis[i].gain = {0.0, tempco ? 1.0e-4 : 0.0, gain[i]};
	}
	if (nonlinear) {
		t.axis[0].k2 = 0.004;
		t.axis[0].k3 = 0.012;
		t.axis[2].k3 = -0.008;
	}
	if (cross)
		t.cross_axis = {{{1.0, 0.012, -0.008}, {0.015, 1.0, 0.006}, {-0.010, 0.009, 1.0}}};
	return t;
}

} // namespace tilt::test
