// SPDX-License-Identifier: MIT
// The live accuracy estimate of a running measurement (± degrees, worst case):
// the Table 1 budget with each term set from what the calibration did, the noise
// measured now, the distance of the temperature from the calibration points and
// the current angle.
//
// Model (all terms in mg, summed worst case like Table 1):
//   sensitivity   30 uncalibrated or zero only; 0 after flip or six-position
//   initial offset 15 uncalibrated; 0 after zero, flip or six-position
//   nonlinearity  10 (the article's figure over ±500 mg); 0 after linearity
//   fit residual  residual_rms of the calibration: what the fit left unexplained
//   offset variation: uncalibrated 50. Calibrated: 10 (stress, ageing: the 20 %
//                 not due to temperature) + 40 · f, where f is
//                   no temperature compensation: min(1, d / drift_distance),
//                     d = distance to the nearest calibration temperature;
//                   compensation from 2 points: max(0.25, outside) — a line
//                     leaves the parabola's curvature (taken as a quarter);
//                   from 3 or more: outside = min(1, d_out / drift_distance),
//                     d_out = distance outside the span of the points (0 inside).
//                 drift_distance defaults to 80 °C, the largest distance from
//                 25 °C inside the −40…105 °C range: at that distance the whole
//                 datasheet drift is assumed.
//   noise         k · σ / √n with σ the per-sample rms measured now
// With Table 1's noise (4 mg, n = 1 before, 100 after) this reproduces its
// 129 mg and 22.4 mg. The total E (g) becomes an angle at the current angle θ
// as the larger of asin(sin θ + E) − θ and θ − asin(sin θ − E): asin(E) at level,
// ≈ E / cos θ for small E (the slope of asin).
#pragma once

#include <cstddef>

#include "tilt/budget.hpp"
#include "tilt/calibration.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct accuracy_model {
	milli_g sensitivity_error{30.0};
	milli_g initial_offset{15.0};
	milli_g nonlinearity{10.0};
	milli_g offset_variation{50.0};
	double temperature_share = 0.8; // of offset_variation
	double two_point_fraction = 0.25;
	celsius drift_distance{80.0};
	double k_sigma = 6.0;
};

struct accuracy_estimate {
	budget_result budget; // the terms used (fit residual included in nonlinearity)
	degrees accuracy{0.0};
};

// The offset-variation term (mg) of the model above at temperature t.
[[nodiscard]] milli_g offset_variation_at(const calibration &cal, celsius t,
					  const accuracy_model &model = {});

[[nodiscard]] accuracy_estimate estimate_accuracy(const calibration &cal, milli_g noise_rms,
						  std::size_t averaged, celsius t, degrees angle,
						  const accuracy_model &model = {});

// Angle error (degrees, ≥ 0) at angle θ for an acceleration error e (≥ 0).
[[nodiscard]] degrees angle_error(g_force e, degrees angle);

} // namespace tilt
