// SPDX-License-Identifier: MIT
#include "tilt/offset_tracking.hpp"

#include <utility>

namespace tilt {

offset_tracking::offset_tracking(offset_tracker tracker, const stationary_period_config &periods,
				 bool apply)
	: tracker_(std::move(tracker)), collector_(periods), apply_(apply)
{
}

bool offset_tracking::offer(pipeline &p)
{
	last_ = tracker_.add(calibrated_period(p.current_calibration(), collector_.last()));
	if (last_ == period_verdict::kept)
		apply_to(p);
	return true;
}

bool offset_tracking::observe(const sample &s, pipeline &p)
{
	// A sample the pipeline rejected (beyond the physical range) is not data.
	if (p.samples() == samples_seen_)
		return false;
	samples_seen_ = p.samples();
	if (!collector_.push(s, p.stationary()))
		return false;
	return offer(p);
}

bool offset_tracking::finish(pipeline &p)
{
	if (!collector_.flush())
		return false;
	return offer(p);
}

void offset_tracking::apply_to(pipeline &p) const
{
	if (!apply_) {
		p.set_offset_correction({});
		return;
	}
	p.set_offset_correction(tracker_.correction());
}

void offset_tracking::reset(pipeline &p)
{
	tracker_.reset();
	collector_.reset();
	apply_to(p);
}

} // namespace tilt
