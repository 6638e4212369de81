// SPDX-License-Identifier: MIT
#include "capture_session.hpp"

#include "tilt/error.hpp"
#include "tilt/orientation_check.hpp"
#include "tilt1_api.hpp"

namespace tiltd {

capture_session::capture_session(const tilt::sensor_info &part, tilt::position where,
				 std::size_t samples, const tilt::stationarity_config &stationarity,
				 std::chrono::nanoseconds motion_timeout,
				 std::chrono::nanoseconds progress_interval)
	: capture_(where, samples, stationarity, motion_timeout), axes_(part.accel_axes),
	  temperature_known_(part.has_temperature), name_(tilt::to_string(where)),
	  interval_(progress_interval)
{
	progress_ = capture_.progress();
}

capture_step capture_session::push(const tilt::sample &s, std::chrono::nanoseconds now)
{
	capture_step step;
	if (state_ != tilt::capture_state::running)
		return step;
	const std::size_t restarts = progress_.restarts;
	progress_ = capture_.push(s);
	if (capture_.finished())
		conclude();
	progress_.state = state_;
	step.finished = state_ != tilt::capture_state::running;
	// A restart is news the user must see at once (the count went back to 0);
	// otherwise at most one progress signal per interval, and always the last.
	const bool restarted = progress_.restarts != restarts;
	if (step.finished || restarted || !last_progress_ || now - *last_progress_ >= interval_) {
		step.progress_due = true;
		last_progress_ = now;
	}
	return step;
}

void capture_session::conclude()
{
	if (capture_.state() == tilt::capture_state::failed) {
		state_ = tilt::capture_state::failed;
		failure_ = capture_.failure();
		failure_error_ = tilt1::error::not_stationary;
		return;
	}
	tilt::capture_result r = capture_.result();
	r.temperature_known = temperature_known_;
	try {
		tilt::check_orientation(r, axes_);
	} catch (const tilt::implausible_capture_error &e) {
		state_ = tilt::capture_state::failed;
		failure_ = e.what();
		failure_error_ = tilt1::error::implausible_capture;
		return;
	}
	result_ = r;
	state_ = tilt::capture_state::done;
}

tilt::capture_result capture_session::result() const
{
	if (!result_)
		throw tilt::calibration_error("capture at " + name_ + " is not done" +
					      (failure_.empty() ? std::string() : ": " + failure_));
	return *result_;
}

} // namespace tiltd
