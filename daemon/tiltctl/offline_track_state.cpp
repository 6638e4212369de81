// SPDX-License-Identifier: MIT
#include "offline_track_state.hpp"

#include <cstdio>
#include <utility>

#include "tilt/atomic_file.hpp"
#include "tilt/error.hpp"

namespace tiltctl {

namespace {
constexpr const char *axis_names[] = {"x", "y", "z"};
} // namespace

replay_tracking::replay_tracking(std::string path, const std::string &model,
				 const std::string &serial, const tilt::calibration &cal,
				 tilt::pipeline &p)
	: path_(std::move(path)), binding_(tilt::binding_for(model, serial, cal)),
	  tracking_(tilt::offset_tracker({}, cal.accel_axes))
{
	// A FILE that cannot be replaced is refused before the replay runs.
	tilt::check_replaceable(path_);
	const auto r = tilt::load_tracker_state(path_, binding_, tracking_.tracker());
	if (r.status == tilt::tracker_load_status::other_calibration)
		throw tilt::store_error(path_ + ": the state tracks calibration " + r.calibration_crc32 +
					", not this one (" + binding_.calibration_crc32 +
					"): a new calibration starts tracking afresh — remove the "
					"file or name another");
	loaded_ = r.status == tilt::tracker_load_status::loaded;
	seen_before_ = tracking_.tracker().periods_seen();
	tracking_.apply_to(p);
}

void replay_tracking::finish(tilt::pipeline &p)
{
	tracking_.finish(p);
	tilt::save_tracker_state(path_, tracking_.tracker(), binding_);
}

nlohmann::json replay_tracking::summary_json(tilt::celsius t) const
{
	const auto &tr = tracking_.tracker();
	nlohmann::json axes = nlohmann::json::array();
	const auto at = tr.at(t);
	for (std::size_t i = 0; i < 3; ++i)
		axes.push_back({{"axis", axis_names[i]},
				{"tracked", at[i].tracked},
				{"offset_mg", tilt::to_mg(at[i].offset).value()},
				{"uncertainty_mg", at[i].uncertainty.value()}});
	return {{"state", path_},
		{"loaded", loaded_},
		{"accel_axes", tr.accel_axes()},
		{"periods_seen", tr.periods_seen()},
		{"periods_this_run", tr.periods_seen() - seen_before_},
		{"periods_rejected", tr.periods_rejected()},
		{"periods_kept", tr.periods_kept()},
		{"periods_used", tr.periods_used()},
		{"temperature_c", t.value()},
		{"axes", axes}};
}

void replay_tracking::print_summary(tilt::celsius t) const
{
	const auto &tr = tracking_.tracker();
	std::printf("  offset tracking (%s%s): %llu stationary periods seen (%llu in this capture), "
		    "%zu used\n",
		    path_.c_str(), loaded_ ? "" : ", new", static_cast<unsigned long long>(tr.periods_seen()),
		    static_cast<unsigned long long>(tr.periods_seen() - seen_before_), tr.periods_used());
	if (tr.accel_axes() < 3) {
		std::printf("    a 2-axis part: no |a| = 1 g constraint, nothing is corrected\n");
		return;
	}
	const auto at = tr.at(t);
	for (std::size_t i = 0; i < 3; ++i) {
		if (at[i].tracked)
			std::printf("    %s: %+.2f mg ± %.2f mg at %.1f °C\n", axis_names[i],
				    tilt::to_mg(at[i].offset).value(), at[i].uncertainty.value(), t.value());
		else
			std::printf("    %s: not tracked (± %.1f mg: the orientations seen do not make "
				    "it observable)\n",
				    axis_names[i], at[i].uncertainty.value());
	}
}

} // namespace tiltctl
