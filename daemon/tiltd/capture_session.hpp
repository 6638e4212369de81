// SPDX-License-Identifier: MIT
// One Capture call in progress: the orientation capture fed from the sample path,
// with CaptureProgress rate-limited on the daemon's clock. Pure (the clock is
// passed in), so the state machine is tested without a bus or a sensor.
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

#include "tilt/capture.hpp"

namespace tiltd {

struct capture_step {
	bool progress_due = false; // emit CaptureProgress now
	bool finished = false;     // done or failed: reply to the caller
};

class capture_session {
public:
	capture_session(tilt::position where, std::size_t samples,
			const tilt::stationarity_config &stationarity,
			std::chrono::nanoseconds motion_timeout,
			std::chrono::nanoseconds progress_interval);

	// One sample; `now` is the daemon's monotonic clock.
	capture_step push(const tilt::sample &s, std::chrono::nanoseconds now);

	[[nodiscard]] const tilt::capture_progress &progress() const { return progress_; }
	[[nodiscard]] tilt::capture_state state() const { return capture_.state(); }
	[[nodiscard]] const std::string &failure() const { return capture_.failure(); }
	[[nodiscard]] const std::string &position_name() const { return name_; }
	// Throws tilt::calibration_error unless done.
	[[nodiscard]] tilt::capture_result result() const { return capture_.result(); }

private:
	tilt::orientation_capture capture_;
	std::string name_;
	std::chrono::nanoseconds interval_;
	std::optional<std::chrono::nanoseconds> last_progress_;
	tilt::capture_progress progress_;
};

} // namespace tiltd
