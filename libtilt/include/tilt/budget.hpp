// SPDX-License-Identifier: MIT
// The article's Table 1 error budget: the worst-case sum of the error
// contributions of an accelerometer used as an inclinometer, in mg, and the
// worst-case angle error asin(total) at level. Also the k-sigma factor that a
// mission profile (M runs, E allowed exceedances) asks of the noise.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "tilt/units.hpp"

namespace tilt {

struct budget_inputs {
	milli_g sensitivity_error{0.0};
	milli_g initial_offset{0.0};
	milli_g nonlinearity{0.0};
	milli_g offset_variation{0.0};
	milli_g noise_rms{0.0};    // per sample
	std::size_t averaging = 1; // samples averaged, n ≥ 1
	double k_sigma = 6.0;      // peak noise = k · rms / √n
};

struct budget_result {
	budget_inputs inputs;
	milli_g sensitivity_error{0.0};
	milli_g initial_offset{0.0};
	milli_g nonlinearity{0.0};
	milli_g offset_variation{0.0};
	milli_g noise{0.0}; // k · rms / √n
	milli_g total{0.0};
	degrees worst_case{0.0}; // asin(total / 1 g), 90° when total ≥ 1 g
};

[[nodiscard]] budget_result compute_budget(const budget_inputs &in);

// Table 1 of the article (ADXC1500/1501): 129 mg → 7.4° before calibration,
// 22.4 mg → 1.28° after two-point and three-point calibration and 100× averaging.
[[nodiscard]] budget_inputs table1_before();
[[nodiscard]] budget_inputs table1_after();

// Inverse of the standard normal CDF (Acklam's rational approximation refined by
// one Halley step on erfc: relative error below 1e-15). p in (0, 1).
[[nodiscard]] double inverse_normal_cdf(double p);

// k with P(|z| > k) = r for a standard Gaussian z, i.e. k = Φ⁻¹(1 − r/2).
[[nodiscard]] double k_sigma_for_probability(double r);
// From a mission profile: r = exceedances / runs (the article's E = M × r).
[[nodiscard]] double k_sigma_for_mission(double runs, double exceedances);

// A printable table, one column per named result (e.g. "Before", "After").
[[nodiscard]] std::string
format_budget_table(const std::vector<std::pair<std::string, budget_result>> &columns);

} // namespace tilt
