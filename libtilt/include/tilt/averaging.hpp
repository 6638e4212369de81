// SPDX-License-Identifier: MIT
// Averaging of C channels (accelerometer axes): a block mean, a running window
// mean, and the live noise estimate. Averaging n uncorrelated samples divides the
// rms noise by √n (the article's N_AVG = σ²/n).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace tilt {

// Per-sample rms of one channel and the rms of the mean of `n` of them.
struct noise_estimate {
	double sample_rms = 0.0;
	double mean_rms = 0.0; // sample_rms / √n
	std::size_t n = 0;
};

[[nodiscard]] inline noise_estimate make_noise_estimate(double variance, std::size_t n)
{
	const double s = variance > 0.0 ? std::sqrt(variance) : 0.0;
	return {s, n ? s / std::sqrt(static_cast<double>(n)) : 0.0, n};
}

// Sums are kept relative to the first sample after a reset (a shifted-data sum):
// values near 1 g then add up as small numbers, so the variance Σx²/n − x̄² does
// not lose its digits to cancellation.
template <std::size_t C>
class block_mean {
public:
	using value_type = std::array<double, C>;

	explicit block_mean(std::size_t n) : n_(n ? n : 1) {}

	// Returns true when this sample completed a block; block() then holds it.
	bool push(const value_type &x)
	{
		if (count_ == 0)
			shift_ = x;
		for (std::size_t c = 0; c < C; ++c) {
			const double d = x[c] - shift_[c];
			sum_[c] += d;
			sq_[c] += d * d;
		}
		if (++count_ < n_)
			return false;
		for (std::size_t c = 0; c < C; ++c) {
			const double m = sum_[c] / static_cast<double>(n_);
			block_[c] = shift_[c] + m;
			block_var_[c] = variance_of(sq_[c], m, n_);
		}
		blocks_ += 1;
		count_ = 0;
		sum_ = {};
		sq_ = {};
		return true;
	}

	[[nodiscard]] std::size_t size() const { return n_; }
	// Samples in the block being filled.
	[[nodiscard]] std::size_t filling() const { return count_; }
	// Completed blocks since construction or reset().
	[[nodiscard]] std::size_t blocks() const { return blocks_; }
	// The last completed block (zeros before the first).
	[[nodiscard]] const value_type &block() const { return block_; }
	[[nodiscard]] noise_estimate noise(std::size_t c) const { return make_noise_estimate(block_var_[c], n_); }
	// Mean of the partial block being filled (zeros when empty).
	[[nodiscard]] value_type partial() const
	{
		value_type m{};
		if (count_)
			for (std::size_t c = 0; c < C; ++c)
				m[c] = shift_[c] + sum_[c] / static_cast<double>(count_);
		return m;
	}

	void reset()
	{
		count_ = 0;
		blocks_ = 0;
		sum_ = {};
		sq_ = {};
		block_ = {};
		block_var_ = {};
	}

private:
	static double variance_of(double sq, double mean_shifted, std::size_t n)
	{
		// Population variance of the block: the noise of the samples themselves.
		const double v = sq / static_cast<double>(n) - mean_shifted * mean_shifted;
		return v > 0.0 ? v : 0.0;
	}

	std::size_t n_;
	std::size_t count_ = 0;
	std::size_t blocks_ = 0;
	value_type shift_{};
	value_type sum_{};
	value_type sq_{};
	value_type block_{};
	value_type block_var_{};
};

// Mean of the last n samples, O(1) per sample. The ring buffer is allocated once
// by the constructor; push() never allocates. Incremental add/subtract of sums
// accumulates rounding error, so the sums are recomputed exactly from the buffer
// once per 16 windows (amortised O(1), a fraction of an operation per sample),
// which bounds the drift forever: between two recomputations the error grows by
// about 16·n roundings of values of the size of the noise.
template <std::size_t C>
class running_mean {
public:
	using value_type = std::array<double, C>;

	explicit running_mean(std::size_t n)
		: ring_(n ? n : 1), cap_(ring_.size())
	{
	}

	void push(const value_type &x)
	{
		// Work on local copies: a store into the ring could alias the sums, and
		// the compiler would then keep every sum in memory.
		value_type sum = sum_;
		value_type sq = sq_;
		double *slot = ring_[head_].data();
		if (count_ == cap_) {
#pragma GCC unroll 4
			for (std::size_t c = 0; c < C; ++c) {
				const double d = x[c] - shift_[c];
				const double o = slot[c];
				sum[c] += d - o;
				sq[c] += (d - o) * (d + o);
				slot[c] = d;
			}
		} else {
			if (count_ == 0)
				shift_ = x;
#pragma GCC unroll 4
			for (std::size_t c = 0; c < C; ++c) {
				const double d = x[c] - shift_[c];
				sum[c] += d;
				sq[c] += d * d;
				slot[c] = d;
			}
			++count_;
		}
		sum_ = sum;
		sq_ = sq;
		// The exact recomputation is counted in windows, at the wrap of the
		// ring: one test per sample instead of a counter and a test.
		if (++head_ == cap_) {
			head_ = 0;
			if (++windows_ == exact_windows)
				recompute();
		}
	}

	[[nodiscard]] std::size_t capacity() const { return cap_; }
	[[nodiscard]] std::size_t size() const { return count_; }
	[[nodiscard]] bool full() const { return count_ == cap_; }
	[[nodiscard]] bool empty() const { return count_ == 0; }

	// Mean of the samples in the window (zeros when empty).
	[[nodiscard]] value_type mean() const
	{
		value_type m{};
		if (count_)
			for (std::size_t c = 0; c < C; ++c)
				m[c] = shift_[c] + sum_[c] / static_cast<double>(count_);
		return m;
	}

	// Population variance of channel c over the window.
	[[nodiscard]] double variance(std::size_t c) const
	{
		if (count_ < 2)
			return 0.0;
		const double n = static_cast<double>(count_);
		const double m = sum_[c] / n;
		const double v = sq_[c] / n - m * m;
		return v > 0.0 ? v : 0.0;
	}

	[[nodiscard]] noise_estimate noise(std::size_t c) const
	{
		return make_noise_estimate(variance(c), count_);
	}

	void reset()
	{
		count_ = 0;
		head_ = 0;
		windows_ = 0;
		sum_ = {};
		sq_ = {};
	}

private:
	// Re-centre the stored values on their mean, then sum them exactly. Without
	// the re-centring a window that started far from where the signal now is
	// (another orientation) would keep large shifted values and lose the
	// variance's digits to cancellation.
	void recompute()
	{
		windows_ = 0;
		if (count_ == 0)
			return;
		value_type centre{};
		for (std::size_t i = 0; i < count_; ++i)
			for (std::size_t c = 0; c < C; ++c)
				centre[c] += ring_[i][c];
		for (std::size_t c = 0; c < C; ++c) {
			centre[c] /= static_cast<double>(count_);
			shift_[c] += centre[c];
		}
		value_type s{};
		value_type q{};
		for (std::size_t i = 0; i < count_; ++i)
			for (std::size_t c = 0; c < C; ++c) {
				const double d = ring_[i][c] - centre[c];
				ring_[i][c] = d;
				s[c] += d;
				q[c] += d * d;
			}
		sum_ = s;
		sq_ = q;
	}

	std::vector<value_type> ring_;
	static constexpr std::size_t exact_windows = 16;
	std::size_t cap_;
	std::size_t head_ = 0;
	std::size_t count_ = 0;
	std::size_t windows_ = 0; // ring wraps since the last exact recomputation
	value_type shift_{};
	value_type sum_{};
	value_type sq_{};
};

} // namespace tilt
