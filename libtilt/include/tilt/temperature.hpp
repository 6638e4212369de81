// SPDX-License-Identifier: MIT
// Temperature compensation of a coefficient (offset in g, or gain) from its
// values at two or three temperature points, following the article's steps:
//   1. cancel the value at ambient:           ΔN0 = v(T_amb)
//   2. a line through hot:                    ΔN_p = v(T_hot) − ΔN0,
//                                             slope = ΔN_p / (T_hot − T_amb)
//   3. the parabola through (T_cold, ΔN2), (T_amb, 0), (T_hot, 0) for what the
//      line leaves at cold:                   ΔN2 = v(T_cold) − ΔN0 − slope·(T_cold − T_amb)
// The sum is v(T) = a·dT² + b·dT + c with dT = T − reference, which is what
// axis_calibration::offset / gain hold. Two points give the line only; more than
// three are fitted by least squares (intermediates then evaluated on the fit).
#pragma once

#include <span>

#include "tilt/calibration.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct temperature_point {
	celsius t;
	double value = 0.0; // the coefficient at t (g for an offset, unitless gain)
};

struct temperature_fit {
	quadratic poly; // of dT = T − reference
	celsius reference{25.0};
	celsius ambient{25.0}; // the point nearest the reference
	celsius hot{25.0};     // the other points (hot = cold with two points)
	celsius cold{25.0};
	unsigned points = 0;
	double dn0 = 0.0;  // ΔN0
	double dn_p = 0.0; // ΔN_p, at hot after step 1
	double dn2 = 0.0;  // ΔN2, at cold after steps 1 and 2 (0 with two points)
	double slope = 0.0; // step 2 line, per °C
};

// Points must be at least min_separation apart; one point gives a constant.
// Throws calibration_error for no points or points too close together.
[[nodiscard]] temperature_fit fit_temperature(std::span<const temperature_point> points,
					      celsius reference,
					      celsius min_separation = celsius(2.0));

} // namespace tilt
