// SPDX-License-Identifier: MIT
#include "tilt/physical_range.hpp"

#include <algorithm>
#include <cmath>

namespace tilt {

bool in_physical_range(const sample &s, const physical_range &range)
{
	// Written as "within", so a NaN (every comparison false) is out of range.
	const double a = range.accel.value();
	const unsigned n = std::min(s.accel_axes, 3u);
	for (unsigned i = 0; i < n; ++i)
		if (!(std::fabs(s.accel[i].value()) <= a))
			return false;
	const double t = s.temperature.value();
	return std::fabs(s.yaw_rate.value()) <= range.yaw_rate.value() &&
	       t >= range.temperature_min.value() && t <= range.temperature_max.value();
}

} // namespace tilt
