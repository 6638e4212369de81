// SPDX-License-Identifier: MIT
#include "alarm.hpp"

#include <algorithm>
#include <cmath>

namespace tiltd {

bool slope_alarm::update(double pitch_deg, double roll_deg)
{
	if (std::isnan(pitch_deg) || std::isnan(roll_deg))
		return active_;
	const double worst = std::max(std::fabs(pitch_deg), std::fabs(roll_deg));
	if (!active_ && worst > angle_)
		active_ = true;
	else if (active_ && worst < angle_ - hysteresis_)
		active_ = false;
	return active_;
}

} // namespace tiltd
