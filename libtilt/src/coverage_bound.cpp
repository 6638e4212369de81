// SPDX-License-Identifier: MIT
#include "tilt/coverage_bound.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "tilt/budget.hpp"

namespace tilt {

namespace {

// Grid points over [−R, R]: the step, 2R/512, is the bound's own margin.
constexpr std::size_t grid = 513;
// The grid reaches Σ L_i + 6 σ: the Gaussian tail left out is 2·10⁻⁹.
constexpr double gauss_reach = 6.0;

using density = std::array<double, grid>;

// The running integral of the density (trapezoid), c[0] = 0.
void integrate(const density &f, double h, density &c)
{
	c[0] = 0.0;
	for (std::size_t k = 1; k < grid; ++k)
		c[k] = c[k - 1] + 0.5 * h * (f[k - 1] + f[k]);
}

// f ← f convolved with U(−L, L), L = shift grid steps: (C(x + L) − C(x − L)) / 2L,
// C linear between grid points, 0 before the grid and its total after it.
void convolve_uniform(density &f, const density &c, double shift, double two_l)
{
	const auto whole = static_cast<std::ptrdiff_t>(shift);
	const double frac = shift - static_cast<double>(whole);
	const auto n = static_cast<std::ptrdiff_t>(grid);
	const double total = c[grid - 1];
	// C at k + shift: between c[k + whole] and c[k + whole + 1].
	const auto upper = [&](std::ptrdiff_t k) {
		const std::ptrdiff_t j = k + whole;
		if (j >= n - 1)
			return total;
		return c[static_cast<std::size_t>(j)] +
		       frac * (c[static_cast<std::size_t>(j + 1)] - c[static_cast<std::size_t>(j)]);
	};
	// C at k − shift: between c[k − whole − 1] and c[k − whole].
	const auto lower = [&](std::ptrdiff_t k) {
		const std::ptrdiff_t j = k - whole;
		if (j <= 0)
			return 0.0;
		return c[static_cast<std::size_t>(j)] -
		       frac * (c[static_cast<std::size_t>(j)] - c[static_cast<std::size_t>(j - 1)]);
	};
	const double scale = 1.0 / two_l;
	for (std::ptrdiff_t k = 0; k < n; ++k)
		f[static_cast<std::size_t>(k)] = (upper(k) - lower(k)) * scale;
}

} // namespace

double coverage_bound(std::span<const double> half_widths, double sigma, double coverage)
{
	const double p = std::clamp(coverage, 1e-9, 1.0 - 1e-9);
	const double s = std::fabs(sigma);
	const double z = k_sigma_for_probability(1.0 - p);
	double total = 0.0;
	std::size_t boxes = 0;
	double only = 0.0;
	for (double l : half_widths) {
		const double a = std::fabs(l);
		if (!(a > 0.0))
			continue;
		total += a;
		only = a;
		++boxes;
	}
	const double cap = total + z * s;
	if (boxes == 0)
		return z * s;
	if (boxes == 1 && s == 0.0)
		return p * only;

	// A σ below the step is taken as the step: a wider distribution, so the
	// bound stays on the safe side while the sampled Gaussian stays smooth.
	const double h0 = 2.0 * (total + gauss_reach * s) / static_cast<double>(grid - 1);
	const double se = std::max(s, h0);
	const double r = total + gauss_reach * se;
	const double h = 2.0 * r / static_cast<double>(grid - 1);

	// The Gaussian from its peak outwards (grid point `mid` is x = 0), by its
	// ratio from one point to the next, exp(−(2j + 1)h² / 2σ²), itself a
	// geometric sequence: two multiplications a point, no exp; a tail that
	// underflows stays 0.
	density f{};
	density c{};
	constexpr std::size_t mid = (grid - 1) / 2;
	f[mid] = 1.0 / (se * std::sqrt(2.0 * std::numbers::pi));
	double ratio = std::exp(-0.5 * h * h / (se * se));
	const double step = std::exp(-h * h / (se * se));
	for (std::size_t j = 1; j <= mid; ++j) {
		f[mid + j] = f[mid + j - 1] * ratio;
		f[mid - j] = f[mid + j];
		ratio *= step;
	}
	for (double l : half_widths) {
		const double a = std::fabs(l);
		if (!(a > 0.0))
			continue;
		integrate(f, h, c);
		convolve_uniform(f, c, a / h, 2.0 * a);
	}
	integrate(f, h, c);
	// Symmetric: the bound is where the cumulative reaches (1 + p) / 2 of the mass.
	const double target = 0.5 * (1.0 + p) * c[grid - 1];
	const auto it = std::lower_bound(c.begin(), c.end(), target);
	if (it == c.end() || it == c.begin())
		return cap;
	const auto k = static_cast<std::size_t>(it - c.begin());
	const double frac = (target - c[k - 1]) / (c[k] - c[k - 1]);
	const double x = -r + h * (static_cast<double>(k - 1) + frac);
	return std::min(cap, x + h);
}

double coverage_bound_cache::bound(std::span<const double> half_widths, double sigma, double coverage)
{
	const double s = std::fabs(sigma);
	if (sigma_ >= 0.0 && coverage == coverage_ && half_widths.size() == widths_.size() && s <= sigma_ &&
	    s >= sigma_floor_) {
		double moved = 0.0, grown = 0.0;
		for (std::size_t i = 0; i < widths_.size(); ++i) {
			const double d = std::fabs(half_widths[i]) - widths_[i];
			moved += std::fabs(d);
			grown += std::max(0.0, d);
		}
		if (moved <= tolerance_ * scale_)
			return bound_ + grown;
	}
	widths_.resize(half_widths.size());
	double total = s;
	for (std::size_t i = 0; i < half_widths.size(); ++i) {
		widths_[i] = std::fabs(half_widths[i]);
		total += widths_[i];
	}
	scale_ = total;
	coverage_ = coverage;
	// σ (the noise measured over a short mean) moves more from one reading to
	// the next than the half-widths: it gets four times the tolerance. Below,
	// a quarter of σ at most, so that a mean growing longer (σ falling as 1/√n)
	// sees its bound fall.
	const double raise = 4.0 * tolerance_ * total;
	sigma_ = s + raise;
	sigma_floor_ = std::max(s - raise, 0.75 * s);
	bound_ = coverage_bound(widths_, sigma_, coverage);
	++computed_;
	return bound_;
}

} // namespace tilt
