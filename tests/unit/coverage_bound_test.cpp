// SPDX-License-Identifier: MIT
// The quantile of a sum of uniform terms and a Gaussian, against distributions
// whose tails are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "tilt/coverage_bound.hpp"

using namespace tilt;

namespace {

constexpr double z99 = 2.5758293035489004; // Φ⁻¹(0.995)

// Never below the exact quantile, and above it by at most the grid's margin:
// 0.5 % of the support Σ L + 6 σ.
void expect_bound(const std::vector<double> &widths, double sigma, double exact)
{
	const double b = coverage_bound(widths, sigma, 0.99);
	double support = 6.0 * sigma;
	for (double w : widths)
		support += std::fabs(w);
	EXPECT_GE(b, exact - 1e-12);
	EXPECT_LE(b, exact + 0.005 * support);
}

double normal_cdf(double x)
{
	return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

double normal_pdf(double x)
{
	return std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
}

} // namespace

TEST(CoverageBound, AGaussianAloneIsItsOwnFactor)
{
	EXPECT_NEAR(coverage_bound({}, 2.0, 0.99), 2.0 * z99, 1e-9);
	EXPECT_NEAR(coverage_bound({}, 1.0, 0.95), 1.959964, 1e-6);
	EXPECT_EQ(coverage_bound({}, 0.0, 0.99), 0.0);
}

TEST(CoverageBound, OneUniformTermIsNinetyNinePercentOfItsLimit)
{
	const std::vector<double> one{10.0};
	EXPECT_NEAR(coverage_bound(one, 0.0, 0.99), 9.9, 1e-12);
	// The GUM's k·L/√3 would claim 14.9.
}

TEST(CoverageBound, TwoEqualTermsAreTriangular)
{
	// U(−1, 1) + U(−1, 1): density (2 − |x|)/4, P(|X| > b) = (2 − b)²/4 = 1 %:
	// b = 2 − 0.2.
	expect_bound({1.0, 1.0}, 0.0, 1.8);
	// Scaled and with a negative width given (only |L| counts).
	expect_bound({-5.0, 5.0}, 0.0, 9.0);
}

TEST(CoverageBound, UnequalTermsAreTrapezoidal)
{
	// U(−1, 1) + U(−3, 3): flat to 2, then (4 − |x|)/12; P(|X| > b) = (4 − b)²/12.
	expect_bound({1.0, 3.0}, 0.0, 4.0 - std::sqrt(0.12));
	expect_bound({3.0, 1.0}, 0.0, 4.0 - std::sqrt(0.12));
}

TEST(CoverageBound, ThreeEqualTermsAreIrwinHall)
{
	// The sum of three U(−1, 1): beyond 1 the density is (3 − |x|)²/16, so
	// P(|X| > b) = (3 − b)³/24 = 1 %: b = 3 − 0.24^(1/3).
	expect_bound({1.0, 1.0, 1.0}, 0.0, 3.0 - std::cbrt(0.24));
}

TEST(CoverageBound, UniformPlusGaussianInClosedForm)
{
	// U(−1, 1) + N(0, σ²): F(x) = [G(x + 1) − G(x − 1)] / 2 with
	// G(u) = u Φ(u/σ) + σ φ(u/σ). The exact quantile by bisection.
	for (double sigma : {0.1, 0.5, 2.0}) {
		const auto g = [&](double u) { return u * normal_cdf(u / sigma) + sigma * normal_pdf(u / sigma); };
		const auto cdf = [&](double x) { return 0.5 * (g(x + 1.0) - g(x - 1.0)); };
		double lo = 0.0, hi = 1.0 + 10.0 * sigma;
		for (int i = 0; i < 200; ++i) {
			const double mid = 0.5 * (lo + hi);
			(cdf(mid) < 0.995 ? lo : hi) = mid;
		}
		expect_bound({1.0}, sigma, hi);
	}
}

TEST(CoverageBound, NeverAboveTheArithmeticBound)
{
	// Two terms and a Gaussian: at most Σ L + z σ; and always at least the
	// largest term's own 99 %.
	const double b = coverage_bound(std::vector<double>{8.0, 0.5}, 0.2, 0.99);
	EXPECT_LE(b, 8.5 + z99 * 0.2);
	EXPECT_GE(b, 0.99 * 8.0);
	// Many like terms tend to the Gaussian of their variance (central limit):
	// twelve U(−1, 1), σ = 2, within 3 % of 2.576·2.
	const std::vector<double> twelve(12, 1.0);
	EXPECT_NEAR(coverage_bound(twelve, 0.0, 0.99), z99 * 2.0, 0.03 * z99 * 2.0);
}

TEST(CoverageBoundCache, ReusedBoundsAreNeverBelowTheFreshOnes)
{
	// A part at rest read at 10 Hz: the same terms, moved a little by noise
	// (half-widths by up to 0.05 %, σ by up to 10 %), sometimes a step (a
	// temperature band, a new mean). Each answer is checked against a fresh
	// computation of the same terms.
	coverage_bound_cache cache;
	std::uint64_t state = 12345;
	const auto next = [&state] { // xorshift: a fixed sequence in [0, 1)
		state ^= state << 13;
		state ^= state >> 7;
		state ^= state << 17;
		return static_cast<double>(state >> 11) / 9007199254740992.0;
	};
	std::vector<double> base{10.0, 0.5, 8.0, 0.0, 1.0};
	double sigma = 0.45;
	std::size_t calls = 0;
	for (int k = 0; k < 2000; ++k) {
		if (k % 500 == 499)
			base[0] *= 1.2; // a step: recomputed
		std::vector<double> w = base;
		for (double &x : w)
			x *= 1.0 + 0.0005 * (2.0 * next() - 1.0);
		const double s = sigma * (1.0 + 0.1 * (2.0 * next() - 1.0));
		const double fresh = coverage_bound(w, s, 0.99);
		const double reused = cache.bound(w, s, 0.99);
		++calls;
		ASSERT_GE(reused, fresh - 1e-12) << k;
		ASSERT_LE(reused, fresh * 1.03) << k;
	}
	EXPECT_LT(cache.computed(), calls / 4) << "the cache is reused";
	// Other terms, or another coverage: computed afresh.
	const std::size_t before = cache.computed();
	(void)cache.bound(std::vector<double>{10.0, 0.5}, sigma, 0.99);
	EXPECT_EQ(cache.computed(), before + 1);
	(void)cache.bound(std::vector<double>{10.0, 0.5}, sigma, 0.95);
	EXPECT_EQ(cache.computed(), before + 2);
	EXPECT_NEAR(cache.bound(std::vector<double>{10.0, 0.5}, sigma, 0.95),
		    coverage_bound(std::vector<double>{10.0, 0.5}, sigma, 0.95),
		    0.03 * coverage_bound(std::vector<double>{10.0, 0.5}, sigma, 0.95));
}
