// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>

#include "tilt/averaging.hpp"

using namespace tilt;

TEST(BlockMean, OneOutputPerBlock)
{
	block_mean<2> b(4);
	EXPECT_FALSE(b.push({1.0, 10.0}));
	EXPECT_FALSE(b.push({2.0, 10.0}));
	EXPECT_FALSE(b.push({3.0, 10.0}));
	EXPECT_NEAR(b.partial()[0], 2.0, 1e-15);
	EXPECT_TRUE(b.push({4.0, 10.0}));
	EXPECT_NEAR(b.block()[0], 2.5, 1e-15);
	EXPECT_NEAR(b.block()[1], 10.0, 1e-15);
	// Population variance of 1, 2, 3, 4 is 1.25.
	EXPECT_NEAR(b.noise(0).sample_rms, std::sqrt(1.25), 1e-12);
	EXPECT_NEAR(b.noise(0).mean_rms, std::sqrt(1.25) / 2.0, 1e-12);
	EXPECT_EQ(b.noise(1).sample_rms, 0.0);
	EXPECT_EQ(b.filling(), 0u);
	EXPECT_EQ(b.blocks(), 1u);
}

TEST(RunningMean, MatchesTheMeanOfTheLastNSamples)
{
	running_mean<1> r(5);
	std::deque<double> ref;
	std::mt19937_64 rng(7);
	std::uniform_real_distribution<double> u(-1.0, 1.0);
	for (int i = 0; i < 1000; ++i) {
		const double x = u(rng);
		r.push({x});
		ref.push_back(x);
		if (ref.size() > 5)
			ref.pop_front();
		double m = 0.0;
		for (double v : ref)
			m += v;
		m /= static_cast<double>(ref.size());
		double var = 0.0;
		for (double v : ref)
			var += (v - m) * (v - m);
		var /= static_cast<double>(ref.size());
		ASSERT_NEAR(r.mean()[0], m, 1e-13) << i;
		if (ref.size() >= 2) {
			ASSERT_NEAR(r.variance(0), var, 1e-12) << i;
		}
		EXPECT_EQ(r.size(), ref.size());
	}
	EXPECT_TRUE(r.full());
	r.reset();
	EXPECT_TRUE(r.empty());
	EXPECT_EQ(r.mean()[0], 0.0);
}

TEST(RunningMean, StaysExactOverManySamplesNearOneG)
{
	// 1 g plus 4 mg noise for 3 million samples: the incremental sums must not
	// drift from the exact window mean, and the variance must keep its digits.
	running_mean<1> r(1000);
	std::mt19937_64 rng(11);
	std::normal_distribution<double> n(0.0, 0.004);
	std::vector<double> last(1000);
	for (std::size_t i = 0; i < 3'000'000; ++i) {
		const double x = 1.0 + n(rng) + (i < 1000 ? 1e3 : 0.0); // a huge start
		last[i % 1000] = x;
		r.push({x});
	}
	double m = 0.0;
	for (double v : last)
		m += v;
	m /= 1000.0;
	double var = 0.0;
	for (double v : last)
		var += (v - m) * (v - m);
	var /= 1000.0;
	EXPECT_NEAR(r.mean()[0], m, 1e-14);
	EXPECT_NEAR(r.variance(0), var, 1e-12);
	EXPECT_NEAR(std::sqrt(r.variance(0)), 0.004, 0.0004);
}

TEST(Averaging, RmsNoiseFallsWithTheSquareRootOfN)
{
	std::mt19937_64 rng(3);
	std::normal_distribution<double> n(0.0, 0.004);
	for (std::size_t avg : {1u, 16u, 100u}) {
		block_mean<1> b(avg);
		double sq = 0.0;
		int blocks = 0;
		double noise_sum = 0.0;
		while (blocks < 4000)
			if (b.push({n(rng)})) {
				sq += b.block()[0] * b.block()[0];
				noise_sum += b.noise(0).mean_rms;
				++blocks;
			}
		const double rms_of_means = std::sqrt(sq / blocks);
		const double expect = 0.004 / std::sqrt(static_cast<double>(avg));
		EXPECT_NEAR(rms_of_means / expect, 1.0, 0.05) << avg;
		if (avg >= 16) { // the estimate from each block's own spread agrees
			EXPECT_NEAR(noise_sum / blocks / expect, 1.0, 0.05) << avg;
		}
	}
	const auto e = make_noise_estimate(16e-6, 100);
	EXPECT_NEAR(e.sample_rms, 0.004, 1e-15);
	EXPECT_NEAR(e.mean_rms, 0.0004, 1e-15);
}

TEST(RunningMean, AFullScaleSwingLeavesNoCancellationError)
{
	// The pipeline gives it nothing beyond the part's ±2 g: a swing across the
	// whole range, then a small signal, must leave the exact mean as soon as the
	// swing has left the window (not only at the next exact recomputation).
	running_mean<1> r(100);
	std::mt19937_64 rng(5);
	std::normal_distribution<double> n(0.0, 0.004);
	std::vector<double> last(100);
	for (std::size_t i = 0; i < 250; ++i) {
		const double x = i >= 50 && i < 60 ? (i % 2 ? 2.0 : -2.0) : 0.0871 + n(rng);
		last[i % 100] = x;
		r.push({x});
		if (i >= 160) {
			double m = 0.0;
			for (double v : last)
				m += v;
			ASSERT_NEAR(r.mean()[0], m / 100.0, 1e-13) << i;
		}
	}
}
