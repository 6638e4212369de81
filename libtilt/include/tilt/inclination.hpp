// SPDX-License-Identifier: MIT
// Accelerometer → inclination.
//
// Conventions. An accelerometer at rest reads the specific force, +1 g on the axis
// pointing up (as IIO and the article: A = 1 g · sin θ). Vehicle frame: x forward,
// y left, z up. Pitch is positive nose up (x reads +sin θ); roll is positive
// with the left side up / right side down (y reads +sin φ), i.e. a right-handed
// rotation about x. At rest the tri-axis vector is (sin θ, cos θ sin φ, cos θ cos φ).
#pragma once

#include <array>

#include "tilt/units.hpp"

namespace tilt {

struct angle_result {
	degrees angle{0.0};
	// |A| ≥ 1 g on a single axis: the angle is clamped to ±90°. A reading beyond
	// 1 g at rest means an offset/gain error or an acceleration, not a steeper
	// slope; the flag tells the caller the value is a limit, not a measurement.
	bool saturated = false;
};

struct attitude {
	degrees pitch{0.0};
	degrees roll{0.0};
	// Two-axis: x² + y² ≥ 1 g², so z cannot be reconstructed (taken as 0).
	// Three-axis: the vector is (almost) zero (free fall); the angles are 0.
	bool saturated = false;
};

// θ = asin(A / 1 g), clamped to ±90° with saturated set for |A| ≥ 1 g.
[[nodiscard]] angle_result single_axis_inclination(g_force a);

// Two axes in the plane of rotation (one along, one across the slope at level):
// θ = atan2(A_along, A_across), constant sensitivity over 360° (ADI AN-1057).
[[nodiscard]] degrees dual_axis_inclination(g_force along, g_force across);

// pitch = atan2(x, √(y² + z²)), roll = atan2(y, z).
[[nodiscard]] attitude tri_axis_attitude(const std::array<g_force, 3> &a);

// A 2-axis part (x, y only, z assumed up): z is reconstructed as √(1 − x² − y²)
// (1 g at rest) and the tri-axis forms are used, so pitch = asin(x).
[[nodiscard]] attitude two_axis_attitude(g_force x, g_force y);

// z of a part at rest from x and y: √(max(0, 1 − x² − y²)) g.
[[nodiscard]] g_force reconstruct_z(g_force x, g_force y);

} // namespace tilt
