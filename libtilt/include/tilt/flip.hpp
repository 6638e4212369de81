// SPDX-License-Identifier: MIT
// Offset and gain of one axis from captures at known ±1 g / 0 g orientations.
// The article's model: A_out = A_offset + gain · A_actual.
#pragma once

#include <array>
#include <span>

#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct offset_gain {
	g_force offset{0.0};
	double gain = 1.0;
};

// Two-point ±1 g flip: offset = (A₊ + A₋) / 2, gain = (A₊ − A₋) / 2.
// (The article prints gain = 0.5 · (A₊ − A₋) / 2, a factor 2 too small: at
// A₊ − A₋ = 2 g for an ideal part the gain must be 1.)
// Throws calibration_error when A₊ ≤ A₋ (the captures are swapped or stuck).
[[nodiscard]] offset_gain flip_fit(g_force plus_1g, g_force minus_1g);

// Mean of one axis over a capture.
[[nodiscard]] g_force mean_of(std::span<const g_force> values);

// Single-point 0 g offsets from the mean of a level capture: the axis `up` sees
// +1 g (offset = mean − 1 g, gain assumed 1), the others 0 g (offset = mean).
// Axes beyond `axes` get 0.
[[nodiscard]] std::array<g_force, 3> zero_g_offsets(const std::array<g_force, 3> &level_mean,
						     axis up, unsigned axes = 3);

} // namespace tilt
