// SPDX-License-Identifier: MIT
// A simulated ADXC1500/ADXC1501: the ground truth of the dummy backend and of the
// accuracy benchmark. Each error term of the ADI article's Table 1 is drawn once per
// part, within the table's limits, and applied by part::measure().
//
// The transfer function of accelerometer axis i (all values in g, dT = T - 25 °C,
// `age` = operating time since the part was made):
//
//   raw_i = offset_i + temp_i(dT) + drift_i(dT, age)
//         + gain_i · u_i + nonlinearity_i(u_i) + noise
//   u_i   = Σ_j cross_ij · a_j          (a = true acceleration, sensor frame)
//
//   offset_i      initial absolute offset at 25 °C (Table 1: 15 mg)
//   gain_i        1 + sensitivity error; the slope through ±1 g (Table 1: 3 % = 30 mg)
//   temp_i        the calibratable 80 % of the total offset variation: a rotated
//                 parabola b·dT + a·dT², 0 at 25 °C, whose largest |deviation| over
//                 -40…+105 °C is 80 % of the part's variation (Table 1: 50 mg)
//   drift_i       the other 20 %: smooth, non-polynomial, deterministic from the seed,
//                 in temperature and age; 0 at (25 °C, age 0) — what the article's
//                 three-point calibration leaves (10 mg)
//   nonlinearity  deviation from the line through ±1 g; 0 at ±1 g, its largest
//                 |value| over ±500 mg is the drawn value (Table 1: 10 mg)
//   noise         white Gaussian, rms per sample at 1 kHz (Table 1: 24 mg = 6 × 4 mg)
//
// Limits are worst-case bounds: each signed term is drawn from a Gaussian with
// 3σ = limit, truncated at ±limit; magnitudes (the offset variation, the
// nonlinearity) are |truncated Gaussian|. So a part never exceeds Table 1, and a
// population of parts fills the budget like a real lot (most parts well inside).
//
// Everything is deterministic from the seed on every standard library: the random
// numbers come from std::mt19937_64 (fully specified) through this file's own
// distributions, not std::normal_distribution (whose algorithm is unspecified).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <random>
#include <string>

#include "tilt/calibration.hpp"
#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

// Random numbers with a portable definition: mt19937_64 bits, 53-bit uniforms,
// Gaussians by Marsaglia's polar method.
class noise_generator {
public:
	explicit noise_generator(std::uint64_t seed) : engine_(seed) {}

	// Uniform in [0, 1).
	double uniform();
	// Uniform in [lo, hi).
	double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
	// Standard normal.
	double gaussian();
	// Gaussian with 3σ = limit, redrawn until |x| <= limit: "±limit, worst case".
	double bounded(double limit);

private:
	std::mt19937_64 engine_;
	double spare_ = 0.0;
	bool has_spare_ = false;
};

// The distribution limits of a part population. Defaults: the article's Table 1 for
// the accelerometer (ADXC1500/1501), working values for the rest.
struct error_model {
	double sensitivity = 0.03;             // gain error, fraction: 3 % ⇒ 30 mg at 1 g
	milli_g initial_offset{15.0};          // offset at 25 °C
	milli_g nonlinearity{10.0};            // max deviation over ±500 mg
	milli_g offset_variation{50.0};        // total, over temperature, stress, ageing
	double temperature_share = 0.8;        // of offset_variation: the rotated parabola
	milli_g noise_rms{4.0};                // per sample at 1 kHz (24 mg = 6σ peak)
	// Not in Table 1, kept small so the table's totals still hold: a 0.1 % coupling of
	// the other axes (misalignment); the six-position calibration removes it.
	double cross_axis = 0.001;
	// Time over which the non-calibratable drift changes by its full amount: ageing is
	// slow, so a run of minutes sees the temperature part of it only.
	std::chrono::hours ageing_time{24 * 365};
	// Gyroscope (z): bias, sensitivity error, noise per sample at 1 kHz.
	deg_per_s gyro_bias{0.5};
	double gyro_sensitivity = 0.03;
	deg_per_s gyro_noise_rms{0.1};
	// Temperature sensor: offset against the die temperature and noise.
	celsius temperature_offset{1.0};
	celsius temperature_noise_rms{0.02};
	// Quantise and clip like the part's registers (16384 LSB/g ±2 g, 80 LSB/(°/s)
	// ±300 °/s, 0.004 °C/LSB).
	bool quantize = true;

	// The temperature range over which the offset variation is specified.
	static constexpr celsius t_min{-40.0};
	static constexpr celsius t_max{105.0};
	static constexpr celsius t_ref{25.0};

	// A perfect part: no error, no noise (tests of everything downstream).
	[[nodiscard]] static error_model ideal();
};

// The errors of one accelerometer axis of one part, as drawn.
struct part_axis_errors {
	double gain = 1.0;           // 1 + sensitivity error
	double offset = 0.0;         // g at 25 °C, age 0
	double variation = 0.0;      // g, total offset variation of this axis (≥ 0)
	quadratic temperature{};     // g over dT, c = 0: the calibratable 80 %
	// Nonlinearity: n_even·E(u) + n_odd·O(u), E and O each 0 at ±1 g with max 1 over
	// ±0.5 g; |n_even| + |n_odd| is the drawn nonlinearity.
	double nl_even = 0.0;
	double nl_odd = 0.0;
	// Drift: Σ_k w_k·(sin(ω_k·dT + φ_k + ν_k·age/ageing_time) - sin(φ_k)), Σ w_k = limit/2.
	static constexpr std::size_t drift_terms = 3;
	std::array<double, drift_terms> drift_weight{};
	std::array<double, drift_terms> drift_omega{}; // rad/°C
	std::array<double, drift_terms> drift_phase{}; // rad
	std::array<double, drift_terms> drift_ageing{}; // rad over one ageing_time
};

class part {
public:
	std::string model;  // "adxc1500" or "adxc1501"
	std::string serial; // "sim-<seed in hex>"
	unsigned accel_axes = 3;
	std::array<part_axis_errors, 3> axis{};
	matrix3 cross_axis = identity3;
	double gyro_gain = 1.0;
	deg_per_s gyro_bias{};
	celsius temperature_offset{};
	milli_g noise_rms{};
	deg_per_s gyro_noise_rms{};
	celsius temperature_noise_rms{};
	std::chrono::nanoseconds ageing_time{};
	bool quantize = true;

	// One raw reading of the part: true acceleration (sensor frame, g), die
	// temperature, operating time (age) and true yaw rate. `time` becomes the
	// sample's time. No allocation: the 1 kHz hot path of the dummy backend.
	[[nodiscard]] sample measure(const std::array<g_force, 3> &true_accel, celsius temperature,
				     std::chrono::nanoseconds time, noise_generator &rng,
				     deg_per_s true_yaw_rate = deg_per_s(0.0)) const;

	// The same with the offsets (g, per axis, as part::offset()) given: the dummy
	// backend computes them only when temperature or age moved enough to matter.
	[[nodiscard]] sample measure(const std::array<g_force, 3> &true_accel,
				     const std::array<g_force, 3> &offsets, celsius temperature,
				     std::chrono::nanoseconds time, noise_generator &rng,
				     deg_per_s true_yaw_rate) const;

	// The noise-free part of the reading of axis i, for ground truth in tests and
	// benchmarks (what an infinite average would measure).
	[[nodiscard]] g_force expected(std::size_t i, const std::array<g_force, 3> &true_accel,
				       celsius temperature, std::chrono::nanoseconds age) const;

	// The offset of axis i (initial + temperature + drift), in g.
	[[nodiscard]] g_force offset(std::size_t i, celsius temperature,
				     std::chrono::nanoseconds age) const;
	// Its pieces: the calibratable parabola and the non-calibratable drift.
	[[nodiscard]] g_force temperature_offset_of(std::size_t i, celsius temperature) const;
	[[nodiscard]] g_force drift(std::size_t i, celsius temperature,
				    std::chrono::nanoseconds age) const;
	// Deviation from the ±1 g line at the axis input u (g).
	[[nodiscard]] g_force nonlinearity(std::size_t i, g_force u) const;

	// Per-sample noise at another output data rate: white noise rms grows with the
	// square root of the bandwidth (rate/2).
	void set_sample_rate(double hz);

private:
	double noise_scale_ = 1.0;
};

// Draw one part of the population. Deterministic from the seed; accel_axes 2 gives
// an ADXC1500, 3 an ADXC1501.
[[nodiscard]] part draw_part(const error_model &model, std::uint64_t seed, unsigned accel_axes = 3);

// A corner of Table 1: the part an arithmetic worst case describes, every
// accelerometer term of the error model at its limit on axis i with the sign
// sign[i] (+1 or -1; 0 leaves that axis perfect), deterministic:
//   gain          1 + sign·sensitivity                     (3 % = 30 mg at 1 g)
//   offset        sign·initial_offset at 25 °C              (15 mg)
//   temperature   sign·α·dT², reaching sign·temperature_share·offset_variation at
//                 t_max (105 °C, the farthest end from 25 °C) — the calibratable
//                 80 % (40 mg), which a three-point compensation removes exactly
//   drift         the other 20 % (10 mg), all of it ageing: 0 for a new part, sign·
//                 (1 − temperature_share)·offset_variation after ageing_time, at any
//                 temperature — what no calibration of the new part can remove
//   nonlinearity  sign·nonlinearity at ±0.5 g (±30°) through the even shape alone,
//                 so it adds to the error at either sign of the angle (10 mg)
// No cross-axis coupling, gyro error or temperature-sensor error (not in Table 1),
// and no noise: the article counts noise at its 6σ peak of the averaged mean
// (24 mg for one sample, 2.4 mg for 100), which depends on the averaging and which
// a random sequence practically never reaches, so a caller adds it to the samples
// (see tests/bench/accuracy_mc.cpp).
[[nodiscard]] part make_corner_part(const error_model &model, const std::array<int, 3> &sign,
				    unsigned accel_axes = 3);

} // namespace tilt
