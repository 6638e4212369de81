// SPDX-License-Identifier: MIT
// Turning tiltd's simulated part over during a run. The captures of a flip or
// six-position calibration live only in tiltd's memory, so the D-Bus tests and
// the demo need a part that moves on request: the scenario items
//   steps=P1/P2/...   positions as tilt::parse_position (level, ±x, ±y, ±z, angle:DEG)
//   temps=C1/C2/...   die temperatures, °C
// start the part at P1 and C1; SIGUSR1 moves it to the next position, SIGUSR2
// to the next temperature, cyclically.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "tilt/capture.hpp"
#include "tilt/dummy_backend.hpp"

namespace tiltd {

struct dummy_steps {
	std::vector<tilt::position> positions;
	std::vector<tilt::celsius> temperatures;
};

// The steps= and temps= items of a dummy scenario spec (see backend_factory.cpp);
// throws tilt::backend_error for a bad spec, like parse_dummy_scenario().
[[nodiscard]] dummy_steps parse_dummy_steps(const std::string &spec);

// The orientation (pitch, roll) in which the part reads position p's gravity:
// ±x are pitch ±90°, ±y roll ±90°, -z roll 180°, angle:DEG pitch DEG.
[[nodiscard]] tilt::orientation orientation_of(const tilt::position &p);

// A hand turning the part: a few hundred ms of rotation with some shake and yaw,
// so the capture's stationarity test sees the motion; then the part is still.
inline constexpr auto turn_duration = std::chrono::milliseconds(400);
// A climatic chamber needs an hour to settle; the simulation takes a moment, so
// a test waits for Temperature to arrive rather than for a fixed time.
inline constexpr auto temperature_change_duration = std::chrono::milliseconds(1500);

class dummy_steering {
public:
	explicit dummy_steering(dummy_steps steps) : steps_(std::move(steps)) {}

	[[nodiscard]] bool has_positions() const { return steps_.positions.size() > 1; }
	[[nodiscard]] bool has_temperatures() const { return steps_.temperatures.size() > 1; }

	// Start the move to the next position (or temperature) and say what it is,
	// e.g. "+x (step 2 of 3)". Without two of them nothing moves and the text
	// says why.
	std::string next_position(tilt::dummy_backend &b);
	std::string next_temperature(tilt::dummy_backend &b);

private:
	dummy_steps steps_;
	std::size_t position_ = 0;
	std::size_t temperature_ = 0;
};

} // namespace tiltd
