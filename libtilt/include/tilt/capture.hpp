// SPDX-License-Identifier: MIT
// Capturing one orientation for calibration: collect n stationary samples of the
// part held in a known position and reduce them to a mean. The same incremental
// object serves tiltctl/bench (offline, fed from a file or simulation) and tiltd
// (online, fed sample by sample from its event loop).
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

#include "tilt/averaging.hpp"
#include "tilt/physical_range.hpp"
#include "tilt/sample.hpp"
#include "tilt/stationarity.hpp"
#include "tilt/units.hpp"

namespace tilt {

// A known orientation. "+x" means the sensor's x axis points up (it reads +1 g);
// "level" is the mounting position, z up. Two kinds tilt level by DEG, in the
// conventions of inclination.hpp and gravity_in_sensor_frame() (dummy_backend.hpp):
//   "angle:DEG" (alias "pitch:DEG"): nose up by DEG about the y axis, so x reads
//       sin(DEG), y 0 and z cos(DEG) — the pitch of a part at roll 0;
//   "roll:DEG": left side up by DEG about the x axis (right-handed), so x reads 0,
//       y sin(DEG) and z cos(DEG) — the roll of a part at pitch 0.
// The angle captures let the planner fit the nonlinearity of x (angle), y (roll)
// and z (either).
struct position {
	enum class kind { level, x_up, x_down, y_up, y_down, z_up, z_down, angle, roll };
	kind where = kind::level;
	degrees angle{}; // only for kind::angle (about y) and kind::roll (about x)

	// The specific force an ideal part reads in this position (g, sensor frame).
	[[nodiscard]] std::array<g_force, 3> expected() const;
	// An angle or roll capture: between the ±1 g positions, for the linearity fit.
	[[nodiscard]] bool tilted() const { return where == kind::angle || where == kind::roll; }
	friend bool operator==(const position &, const position &) = default;
};

// "level", "+x", "-x", "+y", "-y", "+z", "-z", "angle:DEG" or "pitch:DEG", and
// "roll:DEG" (DEG in −90…90). Throws tilt::calibration_error naming the bad text
// and the accepted forms.
[[nodiscard]] position parse_position(std::string_view text);
// The inverse of parse_position ("angle:12.5", "roll:-30"; shortest exact
// decimal). A pitch is always written "angle:", the form tiltd's D-Bus API names.
[[nodiscard]] std::string to_string(const position &p);

struct capture_config {
	std::size_t samples = 1000; // stationary samples to average
	stationarity_config stationarity{};
	// Continuous motion longer than this fails the capture (sample time).
	std::chrono::nanoseconds motion_timeout = std::chrono::seconds(30);
	// Samples beyond it are rejected (counted, never averaged, never seen by
	// the stationarity detector).
	physical_range range{};
};

// The reduced capture: what calibrate() consumes.
struct capture_result {
	position where;
	std::array<g_force, 3> mean{}; // raw (uncalibrated) accelerometer, sensor frame
	unsigned accel_axes = 3;
	celsius temperature{25.0};     // mean over the capture
	// False when the source has no temperature sensor (a capture file without
	// temp_c): `temperature` is then a placeholder nobody measured, and the
	// calibration gets no temperature point from this capture.
	bool temperature_known = true;
	std::array<milli_g, 3> noise_rms{}; // per-sample rms per axis
	std::size_t samples = 0;
	std::size_t restarts = 0;      // times motion restarted the capture
	std::size_t rejected = 0;      // samples beyond the physical range, dropped
	friend bool operator==(const capture_result &, const capture_result &) = default;
};

enum class capture_state { running, done, failed };

struct capture_progress {
	capture_state state = capture_state::running;
	std::size_t done = 0;  // stationary samples collected in the current attempt
	std::size_t total = 0;
	std::size_t restarts = 0;
	std::size_t rejected = 0; // samples beyond the physical range, dropped
};

class orientation_capture {
public:
	orientation_capture(position where, const capture_config &cfg);
	orientation_capture(position where, std::size_t n_samples,
			    const stationarity_config &stationarity = {},
			    std::chrono::nanoseconds motion_timeout = std::chrono::seconds(30));

	// Feed one sample. Samples in motion are discarded and motion restarts the
	// count; samples beyond cfg.range are dropped and counted; after done or
	// failed further samples are ignored.
	capture_progress push(const sample &s);

	[[nodiscard]] capture_progress progress() const;
	[[nodiscard]] bool finished() const { return state_ != capture_state::running; }
	[[nodiscard]] capture_state state() const { return state_; }
	// Why the capture failed (empty unless failed).
	[[nodiscard]] const std::string &failure() const { return failure_; }
	[[nodiscard]] const position &where() const { return where_; }
	// Throws tilt::calibration_error unless state() == done.
	[[nodiscard]] capture_result result() const;

private:
	position where_;
	capture_config cfg_;
	stationarity_detector detector_;
	block_mean<4> acc_; // x, y, z, temperature
	capture_state state_ = capture_state::running;
	std::size_t restarts_ = 0;
	std::size_t rejected_ = 0;
	unsigned axes_ = 3;
	bool moving_ = false;
	std::chrono::nanoseconds motion_since_{};
	std::string failure_;
};

} // namespace tilt
