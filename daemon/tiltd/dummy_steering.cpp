// SPDX-License-Identifier: MIT
#include "dummy_steering.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tiltd {

tilt::orientation orientation_of(const tilt::position &p)
{
	// Inverse of tilt::gravity_in_sensor_frame(): g = (sin θ, cos θ sin φ, cos θ cos φ).
	const auto g = p.expected();
	const double x = std::clamp(g[0].value(), -1.0, 1.0);
	const double pitch = std::asin(x);
	const double roll = std::abs(x) == 1.0 ? 0.0 : std::atan2(g[1].value(), g[2].value());
	return {tilt::to_deg(tilt::radians(pitch)), tilt::to_deg(tilt::radians(roll))};
}

namespace {

std::string step_text(const std::string &what, std::size_t index, std::size_t count)
{
	return what + " (step " + std::to_string(index + 1) + " of " + std::to_string(count) + ")";
}

} // namespace

std::string dummy_steering::next_position(tilt::dummy_backend &b)
{
	if (!has_positions())
		return "the scenario has no steps=P1/P2/... to move through";
	position_ = (position_ + 1) % steps_.positions.size();
	const auto &to = steps_.positions[position_];
	tilt::scenario_segment turn = tilt::scenario_segment::ramp(turn_duration, orientation_of(to));
	turn.vib = {{tilt::g_force(0.03), tilt::g_force(0.03), tilt::g_force(0.03)}, 3.0};
	turn.mot.yaw_rate = tilt::deg_per_s(15.0);
	b.steer(turn);
	return step_text(tilt::to_string(to), position_, steps_.positions.size());
}

std::string dummy_steering::next_temperature(tilt::dummy_backend &b)
{
	if (!has_temperatures())
		return "the scenario has no temps=C1/C2/... to move through";
	temperature_ = (temperature_ + 1) % steps_.temperatures.size();
	const auto to = steps_.temperatures[temperature_];
	b.steer_temperature(to, temperature_change_duration);
	char text[32];
	std::snprintf(text, sizeof(text), "%g °C", to.value());
	return step_text(text, temperature_, steps_.temperatures.size());
}

} // namespace tiltd
