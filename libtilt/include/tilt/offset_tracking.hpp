// SPDX-License-Identifier: MIT
// In-service offset tracking beside a pipeline: the stationary periods of the
// samples the pipeline took go to the offset tracker, and its correction goes back
// into the pipeline. The one piece tiltd, `tiltctl replay --track-state` and the
// service-life benchmark share.
#pragma once

#include "tilt/offset_tracker.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/sample.hpp"
#include "tilt/stationary_periods.hpp"

namespace tilt {

class offset_tracking {
public:
	explicit offset_tracking(offset_tracker tracker, const stationary_period_config &periods = {},
				 bool apply = true);

	// After pipeline::push(s) took s (returns early for a rejected sample: the
	// pipeline's sample count did not move). True when a stationary period ended
	// and was offered to the tracker: the state changed and may be saved.
	bool observe(const sample &s, pipeline &p);
	// The stream ended: the period in progress ends as at motion.
	bool finish(pipeline &p);

	// Put the tracker's correction (when applying) into the pipeline.
	void apply_to(pipeline &p) const;
	// Forget all tracking (new calibration, ResetOffsetTracking) and the
	// correction in the pipeline.
	void reset(pipeline &p);

	[[nodiscard]] const offset_tracker &tracker() const { return tracker_; }
	[[nodiscard]] offset_tracker &tracker() { return tracker_; }
	[[nodiscard]] period_verdict last_verdict() const { return last_; }
	[[nodiscard]] bool applying() const { return apply_; }

private:
	bool offer(pipeline &p);

	offset_tracker tracker_;
	stationary_period_collector collector_;
	bool apply_;
	std::uint64_t samples_seen_ = 0;
	period_verdict last_ = period_verdict::kept;
};

} // namespace tilt
