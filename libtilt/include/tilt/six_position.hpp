// SPDX-License-Identifier: MIT
// Six-position calibration of a 3-axis part by linear least squares (ST AN4508):
// from captures at ±x, ±y, ±z up (and any other known orientations) fit the 3×4
// matrix W with  A_true = W · [raw; 1], then split W into the per-axis offset and
// gain and the cross-axis matrix of tilt::calibration, so that
// calibration::apply() reproduces W exactly.
#pragma once

#include <array>
#include <span>

#include "tilt/calibration.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct orientation_mean {
	std::array<g_force, 3> raw;      // mean reading
	std::array<g_force, 3> expected; // what an ideal part reads there
};

struct six_position_fit {
	std::array<std::array<double, 4>, 3> w{}; // A_true = W · [raw; 1]
	std::array<g_force, 3> offset{};
	std::array<double, 3> gain{1.0, 1.0, 1.0};
	matrix3 cross_axis = identity3; // unit diagonal: the scale is in gain
	milli_g residual_rms{0.0};
	double condition = 1.0; // of the normal matrix [raw;1]·[raw;1]ᵀ
};

// At least four orientations spanning all three axes. Throws calibration_error
// when there are fewer, or the normal equations are ill-conditioned (the
// orientations do not span the axes, e.g. all captures in one position).
[[nodiscard]] six_position_fit fit_six_position(std::span<const orientation_mean> captures);

// Write the fit into cal at its reference temperature (offset.c, gain.c,
// cross_axis); temperature terms and linearity are left alone.
void store_six_position(const six_position_fit &fit, calibration &cal);

} // namespace tilt
