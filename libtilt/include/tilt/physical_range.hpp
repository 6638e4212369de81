// SPDX-License-Identifier: MIT
// What the part can physically report: the full scale of its output registers
// (ADXC150x: ±2 g at 16384 LSB/g, ±409.6 °/s at 80 LSB/(°/s), 25 °C ± 131.072 °C
// at 0.004 °C/LSB). A sample beyond it (a corrupted file, a broken bus, a bug) is
// not a measurement: the pipeline and the calibration capture reject it and count
// it, like the driver counts frames with a bad CRC, and it never reaches a sum.
#pragma once

#include <cmath>

#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct physical_range {
	// 0.1 % above full scale: the IIO scale is rounded to nano units, so the most
	// negative register value reads a hair beyond -2 g.
	g_force accel{2.002};
	deg_per_s yaw_rate{410.0};
	// −106.1…156.1 °C, as a centre and a half-width (one test per sample)
	celsius temperature_centre{25.0};
	celsius temperature_half_width{131.1};
};

// Every present axis, the rate and the temperature finite and within the range.
// Inline: it runs for every sample (make bench counts it). Written as "within",
// so a NaN (every comparison false) is out of range.
[[nodiscard]] inline bool in_physical_range(const sample &s, const physical_range &range = {})
{
	const double a = range.accel.value();
	return std::fabs(s.accel[0].value()) <= a && std::fabs(s.accel[1].value()) <= a &&
	       (s.accel_axes < 3 || std::fabs(s.accel[2].value()) <= a) &&
	       std::fabs(s.yaw_rate.value()) <= range.yaw_rate.value() &&
	       std::fabs(s.temperature.value() - range.temperature_centre.value()) <=
		       range.temperature_half_width.value();
}

} // namespace tilt
