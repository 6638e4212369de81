// SPDX-License-Identifier: MIT
// The coverage bound of a sum of independent errors: uniform ones (a spec limit
// with nothing known inside it) and one Gaussian (the terms that are measured).
//
// The GUM's shortcut — k·σ of the combination, as if it were Gaussian — is too
// wide when one uniform term dominates (k·L/√3 = 1.49 L for a bound the term
// itself keeps within L) and the arithmetic cap, every limit added, is too wide
// when several do. This computes the distribution's own quantile instead, the
// GUM Supplement 1's propagation of distributions, by numerical convolution: the
// density on a grid, convolved with each uniform term through its running
// integral, the bound read from the cumulative distribution.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace tilt {

// The smallest b with P(|X| ≤ b) ≥ coverage, X = Σ U(−L_i, L_i) + N(0, σ²), the
// terms independent (half-widths L_i and σ in any one unit, the result in it).
// Never below the exact quantile: the grid's step (under 0.5 % of the support) is
// added, and a σ below it is taken as the step. Never above the arithmetic bound
// Σ L_i + z·σ, z the Gaussian's own two-sided factor, which holds whatever the
// shape. coverage in (0, 1).
[[nodiscard]] double coverage_bound(std::span<const double> half_widths, double sigma,
				    double coverage);

// The same bound for terms that change little from one call to the next (a
// reading at 10 Hz of a part at rest): the last bound computed, widened by what
// the terms grew since, while they stay near the terms it was computed for.
// Never below coverage_bound() of the terms given, because the quantile
//   - does not fall when a half-width or σ grows (a wider term, convolved with
//     the others, spreads the sum: Sherman's theorem on peakedness);
//   - grows by at most δ when one half-width grows by δ (scale that term by
//     1 + δ/L: the sum moves by at most δ);
// so the bound is computed with σ raised by 4 × `tolerance` of the scale (the sum
// of the half-widths and σ), and reused, plus the half-widths' growth, while σ
// stays under that and no further below (nor below 3/4 of the σ it was computed
// for: a mean growing longer sees its bound fall), and the half-widths together move by
// less than `tolerance` of the scale: above the exact bound by at most about
// 3 % of the scale with the default (σ moved by 8 × 0.25 %, times the Gaussian's
// 2.576 at most, plus the half-widths' 0.25 %), far less where the half-widths
// dominate. A call with a different
// number of terms or coverage recomputes. One per caller: not thread-safe.
class coverage_bound_cache {
public:
	explicit coverage_bound_cache(double tolerance = 0.0025) : tolerance_(tolerance) {}

	[[nodiscard]] double bound(std::span<const double> half_widths, double sigma, double coverage);

	// How many bounds were computed, not reused (for tests).
	[[nodiscard]] std::size_t computed() const { return computed_; }

private:
	double tolerance_;
	std::vector<double> widths_;
	double sigma_ = -1.0; // σ the bound was computed with (raised); < 0: none yet
	double sigma_floor_ = 0.0; // the smallest σ it serves
	double scale_ = 0.0;
	double coverage_ = 0.0;
	double bound_ = 0.0;
	std::size_t computed_ = 0;
};

} // namespace tilt
