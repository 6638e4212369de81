// SPDX-License-Identifier: MIT
// tiltd's in-service offset tracking: the libtilt tracker beside the daemon's
// pipeline (tilt/offset_tracking.hpp), its state kept in the state directory
// (tilt/offset_tracker_store.hpp) and saved after every stationary period it
// keeps. A state file of another part or a damaged one is never used and never
// overwritten: it is moved aside to offset_tracker.json.refused (.refused.1, … when
// that exists), the journal says
// why, and tracking starts afresh. No bus here: the manager and the bus glue read
// what they publish from status().
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "tilt/calibration.hpp"
#include "tilt/offset_tracker_store.hpp"
#include "tilt/offset_tracking.hpp"
#include "tilt/pipeline.hpp"

namespace tiltd {

inline constexpr const char *offset_tracker_file = "offset_tracker.json";

// What D-Bus and tiltctl status show.
struct offset_tracking_status {
	std::string state; // "off", "tracking", "not possible: 2-axis part", "idle: uncalibrated"
	std::array<double, 3> correction_mg{};
	std::array<double, 3> uncertainty_mg{}; // 3σ; the limit on an untracked axis
	std::uint64_t periods_used = 0;
	std::uint64_t periods_seen = 0;
};

class offset_tracking_service {
public:
	// Tracking of the part (model, serial) under `cal`, on `p`: loads the state
	// from state_dir (or starts afresh) and applies it. enabled false: nothing is
	// tracked or applied. An uncalibrated part is not tracked (the tracker follows
	// what a calibration leaves). Never throws: problems are logged.
	void start(bool enabled, const std::filesystem::path &state_dir, const std::string &model,
		   const std::string &serial, const tilt::calibration &cal, tilt::pipeline &p) noexcept;
	// After pipeline::push(s). Saves the state when a period was kept.
	void on_sample(const tilt::sample &s, tilt::pipeline &p) noexcept;
	// A new calibration (Commit, Import, Reset, SIGHUP reload): start afresh.
	void on_new_calibration(const tilt::calibration &cal, tilt::pipeline &p) noexcept;
	// ResetOffsetTracking: forget every period once the empty state is saved.
	// Throws tilt::store_error (nothing forgotten) when it cannot be saved.
	void reset(tilt::pipeline &p);
	// The service stops (shutdown): the period in progress ends and is saved.
	void stop(tilt::pipeline &p) noexcept;

	[[nodiscard]] offset_tracking_status status(tilt::celsius t) const;
	[[nodiscard]] bool active() const { return tracking_.has_value(); }

private:
	void save() noexcept;

	bool enabled_ = false;
	std::filesystem::path path_;
	std::string model_, serial_;
	unsigned axes_ = 3;
	tilt::tracker_binding binding_;
	std::optional<tilt::offset_tracking> tracking_;
};

} // namespace tiltd
