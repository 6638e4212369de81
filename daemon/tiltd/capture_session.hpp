// SPDX-License-Identifier: MIT
// One Capture call in progress: the orientation capture fed from the sample path,
// with CaptureProgress rate-limited on the daemon's clock. Pure (the clock is
// passed in), so the state machine is tested without a bus or a sensor.
//
// A capture that completes is checked against its position before it is kept
// (tilt::check_orientation: the part's specified errors): one held in another
// position fails here, named ImplausibleCapture, rather than at Compute. Its
// temperature counts as measured only when the part has a temperature sensor.
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

#include "tilt/backend.hpp"
#include "tilt/capture.hpp"

namespace tiltd {

struct capture_step {
	bool progress_due = false; // emit CaptureProgress now
	bool finished = false;     // done or failed: reply to the caller
};

class capture_session {
public:
	// `part`: what the backend reports (accelerometer axes, temperature sensor).
	capture_session(const tilt::sensor_info &part, tilt::position where, std::size_t samples,
			const tilt::stationarity_config &stationarity,
			std::chrono::nanoseconds motion_timeout,
			std::chrono::nanoseconds progress_interval);

	// One sample; `now` is the daemon's monotonic clock.
	capture_step push(const tilt::sample &s, std::chrono::nanoseconds now);

	[[nodiscard]] const tilt::capture_progress &progress() const { return progress_; }
	[[nodiscard]] tilt::capture_state state() const { return state_; }
	// Why it failed, and the D-Bus error that says so (tilt1::error): empty and
	// nullptr unless failed.
	[[nodiscard]] const std::string &failure() const { return failure_; }
	[[nodiscard]] const char *failure_error() const { return failure_error_; }
	[[nodiscard]] const std::string &position_name() const { return name_; }
	// Throws tilt::calibration_error unless done.
	[[nodiscard]] tilt::capture_result result() const;

private:
	void conclude();

	tilt::orientation_capture capture_;
	unsigned axes_;
	bool temperature_known_;
	std::string name_;
	std::chrono::nanoseconds interval_;
	std::optional<std::chrono::nanoseconds> last_progress_;
	tilt::capture_progress progress_;
	tilt::capture_state state_ = tilt::capture_state::running;
	std::optional<tilt::capture_result> result_;
	std::string failure_;
	const char *failure_error_ = nullptr;
};

} // namespace tiltd
