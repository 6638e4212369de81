// SPDX-License-Identifier: MIT
// Nonlinearity of one axis from captures at known angles, after offset, gain and
// cross-axis correction: the term the article leaves in its budget (10 mg).
//
// Model: with a the corrected reading and e the expected value (sin θ),
//   r = a − e = k0 + k1·a + k2·a² + k3·a³,
// a least-squares fit in the measured a, because apply() only knows a. k1 is the
// gain error a flip leaves when the cubic term bends the ±1 g points, k0 the
// offset error the square term leaves at their midpoint. Both are folded into
// the axis' scale (gain or cross-axis row) and offset, with k2/k3 re-derived, so
// that calibration::apply() removes the whole polynomial exactly. A k2/k3-only
// fit would leave those linear and constant residues in the correction.
#pragma once

#include <span>

#include "tilt/calibration.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct linearity_point {
	g_force measured; // after offset, gain and cross-axis correction
	g_force expected;
};

struct linearity_fit {
	double k0 = 0.0;
	double k1 = 0.0;
	double k2 = 0.0;
	double k3 = 0.0;
	milli_g rms_before{0.0}; // of a − e
	milli_g rms_after{0.0};  // of what the polynomial leaves
};

// Needs at least four distinct expected values, one of them strictly between
// 0.05 g and 0.95 g in magnitude (an angle capture); else calibration_error.
[[nodiscard]] linearity_fit fit_linearity(std::span<const linearity_point> points);

// Store the fit for axis ax: the scale of that axis (gain when cross_axis is
// identity in that row and column, else the cross-axis row), its offset and
// k2/k3 are set so apply() yields e for every a. Offsets are shifted with the
// reference-temperature gains.
void store_linearity(const linearity_fit &fit, axis ax, calibration &cal);

} // namespace tilt
