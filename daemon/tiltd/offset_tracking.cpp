// SPDX-License-Identifier: MIT
#include "offset_tracking.hpp"

#include <system_error>

#include "log.hpp"
#include "tilt/error.hpp"

namespace tiltd {

void offset_tracking_service::start(bool enabled, const std::filesystem::path &state_dir,
				    const std::string &model, const std::string &serial,
				    const tilt::calibration &cal, tilt::pipeline &p) noexcept
{
	enabled_ = enabled;
	path_ = state_dir / offset_tracker_file;
	model_ = model;
	serial_ = serial;
	axes_ = cal.accel_axes;
	tracking_.reset();
	p.set_offset_correction({});
	if (!enabled_ || !cal.calibrated())
		return;
	try {
		binding_ = tilt::binding_for(model_, serial_, cal);
		tracking_.emplace(tilt::offset_tracker({}, cal.accel_axes));
		const auto r = tilt::load_tracker_state(path_, binding_, tracking_->tracker());
		if (r.status == tilt::tracker_load_status::other_calibration)
			log_notice("offset tracking: " + path_.string() + " tracks calibration " +
				   r.calibration_crc32 + ", not the active one: starting afresh");
		else if (r.status == tilt::tracker_load_status::loaded)
			log_info("offset tracking: " + std::to_string(tracking_->tracker().periods_kept()) +
				 " stationary periods loaded from " + path_.string());
	} catch (const tilt::error &e) {
		// Never used, never overwritten: moved aside for whoever wants to look.
		// An earlier refused file is kept too: the first free name.
		std::error_code ec;
		std::string aside = path_.string() + ".refused";
		for (int k = 1; std::filesystem::exists(aside, ec) && k < 100; ++k)
			aside = path_.string() + ".refused." + std::to_string(k);
		std::filesystem::rename(path_, aside, ec);
		log_warning(std::string("offset tracking: ") + e.what() + "; " +
			    (ec ? "it could not be moved aside (" + ec.message() + "): not tracking"
				: "moved to " + aside + ", starting afresh"));
		if (ec) {
			tracking_.reset();
			return;
		}
		if (tracking_)
			tracking_->tracker().reset();
	}
	if (tracking_)
		tracking_->apply_to(p);
}

void offset_tracking_service::save() noexcept
{
	if (!tracking_)
		return;
	try {
		tilt::save_tracker_state(path_, tracking_->tracker(), binding_);
	} catch (const tilt::error &e) {
		log_warning(std::string("offset tracking: ") + e.what());
	}
}

void offset_tracking_service::on_sample(const tilt::sample &s, tilt::pipeline &p) noexcept
{
	if (!tracking_)
		return;
	try {
		if (tracking_->observe(s, p) && tracking_->last_verdict() == tilt::period_verdict::kept)
			save();
	} catch (const std::exception &e) {
		log_warning(std::string("offset tracking: ") + e.what());
	}
}

void offset_tracking_service::on_new_calibration(const tilt::calibration &cal,
						 tilt::pipeline &p) noexcept
{
	const std::filesystem::path dir = path_.parent_path();
	start(enabled_, dir, model_, serial_, cal, p);
	if (tracking_) {
		tracking_->reset(p);
		save();
	}
}

void offset_tracking_service::reset(tilt::pipeline &p)
{
	if (!tracking_)
		return;
	// The empty state is saved before the tracker forgets anything: a state
	// directory that refuses it leaves the periods, the file and the correction
	// as they were, and the caller gets the error.
	tilt::offset_tracker empty = tracking_->tracker();
	empty.reset();
	try {
		tilt::save_tracker_state(path_, empty, binding_);
	} catch (const tilt::not_durable_error &e) {
		log_warning(std::string("offset tracking: the reset may not survive a power loss: ") + e.what());
	}
	tracking_->reset(p);
}

void offset_tracking_service::stop(tilt::pipeline &p) noexcept
{
	if (!tracking_)
		return;
	try {
		if (tracking_->finish(p))
			save();
	} catch (const std::exception &e) {
		log_warning(std::string("offset tracking: ") + e.what());
	}
}

offset_tracking_status offset_tracking_service::status(tilt::celsius t) const
{
	offset_tracking_status st;
	const tilt::offset_tracker_config defaults;
	st.uncertainty_mg.fill(defaults.limit.value());
	if (!enabled_) {
		st.state = "off";
		return st;
	}
	if (!tracking_) {
		st.state = "idle: uncalibrated";
		return st;
	}
	const auto &tr = tracking_->tracker();
	st.state = tr.accel_axes() < 3 ? "not possible: 2-axis part" : "tracking";
	const auto at = tr.at(t);
	for (std::size_t i = 0; i < 3; ++i) {
		st.correction_mg[i] = tilt::to_mg(at[i].offset).value();
		st.uncertainty_mg[i] = at[i].uncertainty.value();
	}
	st.periods_used = tr.periods_used();
	st.periods_seen = tr.periods_seen();
	return st;
}

} // namespace tiltd
