// SPDX-License-Identifier: MIT
// One timestamped measurement of the combo sensor, in physical units.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>

#include "tilt/units.hpp"

namespace tilt {

enum axis : std::size_t { axis_x = 0, axis_y = 1, axis_z = 2 };

struct sample {
	// Capture time. For IIO this is the driver's timestamp (CLOCK_MONOTONIC by
	// default); for simulated and replayed data it counts from the start.
	std::chrono::nanoseconds time{};
	// Accelerometer, sensor frame. A 2-axis part (ADXC1500) has accel_axes == 2
	// and accel[axis_z] == 0 g, which must not be used.
	std::array<g_force, 3> accel{};
	unsigned accel_axes = 3;
	deg_per_s yaw_rate{}; // gyroscope, z axis
	celsius temperature{25.0};
};

} // namespace tilt
