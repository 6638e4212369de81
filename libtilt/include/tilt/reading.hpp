// SPDX-License-Identifier: MIT
// What the pipeline produces for publishers: an inclination with its accuracy.
#pragma once

#include <chrono>
#include <cstddef>

#include "tilt/units.hpp"

namespace tilt {

struct reading {
	std::chrono::nanoseconds time{}; // time of the newest sample in the mean
	degrees pitch{};                 // vehicle frame, after the mount matrix
	degrees roll{};
	degrees accuracy{};          // ± degrees: pitch and roll each within it at 99 % (accuracy.hpp)
	celsius temperature{};
	deg_per_s yaw_rate{};
	bool stationary = false;     // the mean holds no sample taken in motion
	std::size_t averaged = 0;    // samples in the mean
	milli_g noise_rms{};         // per-sample rms noise measured now
	// A mean exists and gave finite angles and accuracy. A publisher shows
	// nothing else as a measurement (before the first sample, after a reset).
	bool valid = false;
};

} // namespace tilt
