// SPDX-License-Identifier: MIT
// tiltctl replay --track-state FILE: the offset tracker's state carried from one
// replay to the next, so captures replayed in sequence are one service life.
// The same tracker, collector and store tiltd uses (tilt/offset_tracking.hpp,
// tilt/offset_tracker_store.hpp).
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "tilt/calibration.hpp"
#include "tilt/offset_tracker_store.hpp"
#include "tilt/offset_tracking.hpp"
#include "tilt/pipeline.hpp"

namespace tiltctl {

class replay_tracking {
public:
	// Loads FILE when it exists (a state of another part, a damaged one or one
	// of another calibration is an error: nothing is overwritten) and applies
	// its correction to `p` at once.
	replay_tracking(std::string path, const std::string &model, const std::string &serial,
			const tilt::calibration &cal, tilt::pipeline &p);

	void observe(const tilt::sample &s, tilt::pipeline &p) { tracking_.observe(s, p); }
	// The capture ended: close the period in progress and write FILE atomically.
	void finish(tilt::pipeline &p);

	// {"state": FILE, "loaded": bool, "periods_seen", "periods_used", "axes": […]}
	[[nodiscard]] nlohmann::json summary_json(tilt::celsius t) const;
	// One line per axis at temperature t.
	void print_summary(tilt::celsius t) const;

private:
	std::string path_;
	tilt::tracker_binding binding_;
	tilt::offset_tracking tracking_;
	bool loaded_ = false;
	std::uint64_t seen_before_ = 0;
};

} // namespace tiltctl
