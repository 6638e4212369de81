// SPDX-License-Identifier: MIT
#include "capture_session.hpp"

namespace tiltd {

capture_session::capture_session(tilt::position where, std::size_t samples,
				 const tilt::stationarity_config &stationarity,
				 std::chrono::nanoseconds motion_timeout,
				 std::chrono::nanoseconds progress_interval)
	: capture_(where, samples, stationarity, motion_timeout), name_(tilt::to_string(where)),
	  interval_(progress_interval)
{
	progress_ = capture_.progress();
}

capture_step capture_session::push(const tilt::sample &s, std::chrono::nanoseconds now)
{
	capture_step step;
	if (capture_.finished())
		return step;
	const std::size_t restarts = progress_.restarts;
	progress_ = capture_.push(s);
	step.finished = capture_.finished();
	// A restart is news the user must see at once (the count went back to 0);
	// otherwise at most one progress signal per interval, and always the last.
	const bool restarted = progress_.restarts != restarts;
	if (step.finished || restarted || !last_progress_ || now - *last_progress_ >= interval_) {
		step.progress_due = true;
		last_progress_ = now;
	}
	return step;
}

} // namespace tiltd
