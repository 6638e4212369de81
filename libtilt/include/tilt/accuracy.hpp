// SPDX-License-Identifier: MIT
// The live accuracy of one reading: a 99 % coverage bound (± degrees) on each of
// pitch and roll, built from what is known for this reading, not the sum of every
// worst case.
//
// Method: every term an independent error with a stated distribution, their sum's
// 99 % quantile the bound. Per accelerometer axis i, with a the corrected mean (g):
//   sensitivity    uniform ±s·|a_i| (s = 3 %) without a gain calibration (flip,
//                  six-position); 0 with one
//   initial offset uniform ±15 mg without an offset calibration (zero, flip,
//                  six-position); 0 with one
//   nonlinearity   uniform ±10 mg; 0 after the linearity fit
//   cross-axis     uniform ±c·|a_j| for each other axis j (c = 0.1 %, the part
//                  model's misalignment, not in Table 1); 0 after six-position
//   temperature    uniform ±(share · V)·f: the 80 % of the offset variation V = 50 mg
//     drift        that temperature causes, f the fraction for this temperature:
//                    no compensation: min(1, d / drift_distance), d the distance to
//                      the nearest calibration temperature (uncalibrated: to the
//                      datasheet's 25 °C, where the initial offset is specified);
//                    compensation from 2 points: max(0.25, outside / drift_distance)
//                      (a line leaves the parabola's curvature);
//                    from 3 or more: min(1, outside / drift_distance), outside the
//                      distance beyond the span of the points (0 inside);
//                    temperature unknown (the reading's, or a calibration made
//                      without any temp_c): 1, the full drift over the range.
//   other offset   uniform ±(1 − share)·V (stress, ageing: 10 mg), or, when the
//                  in-service offset tracker follows the axis, its standard
//                  uncertainty instead
//   fit residual   what the calibration left of its captures near this reading:
//                  the rms of the axis' residual points within ±0.25 g of a_i
//                  (calibration::residual_near; residual_rms for a file without
//                  them), already an rms: a standard uncertainty, Gaussian
//   noise          σ_i / √n, σ_i the per-sample rms measured now (the part's
//                  specified noise when fewer than min_noise_samples are averaged,
//                  too few to measure it), Gaussian
// A spec limit ±L with nothing known inside it is a uniform distribution: its
// standard uncertainty is L / √3. Terms are independent, within an axis and
// between axes. A calibration that cannot be verified to be this part's (the part
// is not identified) removes nothing: each term it would remove counts twice, two
// independent uniform terms of its spec limit — the correction may be another
// part's, and the difference of two parts' errors has variance 2·L²/3.
//
// Geometry. The per-axis terms go to pitch and roll through the Jacobian of the
// inclination the pipeline computes (mount matrix; a 2-axis part's z from
// √(1 − x² − y²)): the angle's error is Σ_i ∂θ/∂a_i · e_i, so each uniform term
// of axis i becomes a uniform term of half-width |∂θ/∂a_i|·L, and the Gaussian
// ones combine into σ_g² = Σ_i (∂θ/∂a_i)² g_i². Its standard uncertainty is
// σ_θ² = Σ_i (∂θ/∂a_i)² u_i².
//
// The bound is that sum's own 99 % quantile (coverage_bound: the GUM Supplement
// 1's propagation of distributions, not the GUM's k·σ_θ): where many terms of
// like size combine it is close to 2.576 σ_θ, the Gaussian's; where one uniform
// term of limit L dominates it is close to 0.99 L (k·σ would claim 1.49 L). It
// is never above the arithmetic bound Σ|∂θ/∂a_i|·L + 2.576 σ_g, which holds
// whatever the shape.
#pragma once

#include <array>
#include <cstddef>
#include <optional>

#include "tilt/calibration.hpp"
#include "tilt/coverage_bound.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct accuracy_model {
	double sensitivity = 0.03;       // gain error limit, fraction of the reading
	milli_g initial_offset{15.0};    // at spec_reference
	milli_g nonlinearity{10.0};      // over ±500 mg
	double cross_axis = 0.001;       // coupling of each other axis, fraction
	milli_g offset_variation{50.0};  // temperature, stress and ageing together
	double temperature_share = 0.8;  // of offset_variation
	double two_point_fraction = 0.25;
	celsius drift_distance{80.0};    // the whole temperature drift at this distance
	celsius spec_reference{25.0};    // the datasheet's reference temperature
	milli_g noise_rms{4.0};          // per sample, the part's specification
	std::size_t min_noise_samples = 10;
	double coverage = 0.99;          // of the bound, two-sided
};

// What is known about one reading.
struct accuracy_input {
	// The corrected mean, sensor frame; a 2-axis part's z is the reconstructed one.
	std::array<g_force, 3> accel{g_force(0.0), g_force(0.0), g_force(1.0)};
	unsigned accel_axes = 3;
	matrix3 mount = identity3; // sensor → vehicle, as the pipeline applies it
	// Per-sample rms noise per axis, measured, in corrected units.
	std::array<milli_g, 3> noise_rms{};
	std::size_t averaged = 1;
	// The reading's temperature; nullopt when the source has no temperature sensor.
	std::optional<celsius> temperature{celsius(25.0)};
	// The calibration is known to be this part's (serials matched). False: the part
	// or the calibration carries no serial, nothing proves the correction fits.
	bool part_identified = true;
	// The in-service offset tracker's standard uncertainty per axis (g); nullopt:
	// the axis is not tracked, the spec's stress and ageing term applies.
	std::array<std::optional<g_force>, 3> offset_uncertainty{};
};

// The standard uncertainty of each term on one axis (mg).
struct accuracy_terms {
	milli_g sensitivity{0.0};
	milli_g initial_offset{0.0};
	milli_g nonlinearity{0.0};
	milli_g cross_axis{0.0};
	milli_g temperature_drift{0.0};
	milli_g other_offset{0.0}; // stress and ageing, or the tracker's uncertainty
	milli_g fit_residual{0.0};
	milli_g noise{0.0};
	// Quadrature of all of them; of the Gaussian ones (residual, noise, a tracked
	// offset); and the sum of the uniform terms' half-widths (their limits).
	milli_g combined{0.0};
	milli_g gaussian{0.0};
	milli_g uniform_limit{0.0};
	// Each uniform term's half-width: sensitivity, initial offset, nonlinearity,
	// two cross-axis, drift, stress and ageing; twice each a distrusted
	// calibration claims to remove.
	static constexpr std::size_t max_limits = 14;
	std::array<milli_g, max_limits> limits{};
	std::size_t limit_count = 0;
};

struct accuracy_estimate {
	std::array<accuracy_terms, 3> axis{};
	double coverage = 0.0;        // of the bounds, two-sided (the model's)
	double coverage_factor = 0.0; // Accuracy / its angle's σ: 2.576 for a Gaussian, less when
				      // a uniform term dominates
	degrees pitch_sigma{0.0};     // standard uncertainties
	degrees roll_sigma{0.0};
	degrees pitch{0.0};           // coverage bounds
	degrees roll{0.0};
	degrees accuracy{0.0};        // the larger of the two: what Accuracy publishes
};

// The fraction f of the temperature drift at temperature t (see above); t nullopt:
// unknown, 1.
[[nodiscard]] double temperature_drift_fraction(const calibration &cal, std::optional<celsius> t,
						const accuracy_model &model = {});

// The per-axis terms alone.
[[nodiscard]] std::array<accuracy_terms, 3> accuracy_terms_of(const calibration &cal,
							      const accuracy_input &in,
							      const accuracy_model &model = {});

// The bounds of the last readings, reused while the terms barely move
// (coverage_bound_cache: never below the bound computed afresh). One per
// pipeline; nullptr computes every bound.
struct accuracy_cache {
	coverage_bound_cache pitch, roll;
};

[[nodiscard]] accuracy_estimate estimate_accuracy(const calibration &cal, const accuracy_input &in,
						  const accuracy_model &model = {},
						  accuracy_cache *cache = nullptr);

// Angle error (degrees, ≥ 0) at angle θ for an acceleration error e (≥ 0) on the
// single axis of θ = asin(A): the larger of asin(sin θ + e) − θ and θ − asin(sin θ − e).
[[nodiscard]] degrees angle_error(g_force e, degrees angle);

} // namespace tilt
