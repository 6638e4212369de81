// SPDX-License-Identifier: MIT
#include "calibration_service.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <system_error>

#include "arguments.hpp"
#include "bus_errors.hpp"
#include "log.hpp"
#include "offset_tracking.hpp"
#include "tilt/atomic_file.hpp"
#include "tilt/error.hpp"
#include "tilt/orientation_check.hpp"
#include "tilt/store.hpp"

namespace tiltd {

namespace {
constexpr auto progress_interval = std::chrono::milliseconds(100);

// <path>.refused, or .refused.1, .2 ... when an earlier refused file is there:
// moving one aside never replaces another (it may be the calibration of a part
// that comes back).
std::filesystem::path free_aside_path(const std::filesystem::path &path)
{
	for (unsigned k = 0; k < 1000; ++k) {
		auto aside = path;
		aside += ".refused";
		if (k > 0)
			aside += "." + std::to_string(k);
		std::error_code ec;
		if (!std::filesystem::exists(aside, ec) && !ec)
			return aside;
	}
	throw std::runtime_error("1000 refused calibration files beside " + path.string() +
				 ": remove some");
}
} // namespace

double noise_of(const tilt::capture_result &r)
{
	double sum = 0.0;
	const unsigned n = r.accel_axes < 3 ? r.accel_axes : 3;
	for (unsigned i = 0; i < n; ++i)
		sum += r.noise_rms[i].value() * r.noise_rms[i].value();
	return n ? std::sqrt(sum / n) : 0.0;
}

calibration_service::calibration_service(const sensor_link &link, calibration_hooks hooks)
	: link_(link), hooks_(std::move(hooks))
{
}

calibration_service::~calibration_service()
{
	if (reply_)
		reply_->failed(error::cancelled, "tiltd is stopping");
}

std::string calibration_service::calibration_state() const
{
	return refusal_.empty() ? tilt::steps_to_string(active_.steps) : "refused: " + refusal_;
}

bool calibration_service::verified() const
{
	const tilt::backend *b = link_.backend();
	if (!active_.calibrated())
		return true;
	return b && tilt::check_part_identity(tilt::identity_of(active_), tilt::identity_of(b->info())).verdict ==
			    tilt::identity_verdict::match;
}

std::filesystem::path calibration_service::calibration_path() const
{
	return std::filesystem::path(cfg_.state_dir) / "calibration.json";
}

void calibration_service::apply(const tilt::calibration &cal)
{
	active_ = cal;
	if (hooks_.applied)
		hooks_.applied(active_);
}

tilt::identity_check calibration_service::check_for_part(const tilt::calibration &cal) const
{
	const auto &info = link_.backend()->info();
	auto who = tilt::check_part_identity(tilt::identity_of(cal), tilt::identity_of(info));
	if (who.usable() && cal.accel_axes != info.accel_axes)
		return {tilt::identity_verdict::refused,
			"calibration is of a " + std::to_string(cal.accel_axes) + "-axis part, this part has " +
				std::to_string(info.accel_axes) + " axes"};
	return who;
}

void calibration_service::load()
{
	const auto path = calibration_path();
	refusal_.clear();
	// A write cut short by a power loss (or kill -9) leaves its temp file beside
	// the intact file; nothing reads it, but repeated losses would fill the state
	// directory. tiltd is its only writer and writes nothing at this moment.
	for (const auto &written : {path, path.parent_path() / offset_tracker_file})
		if (const std::size_t n = tilt::remove_stale_temp_files(written))
			log_notice("Removed " + std::to_string(n) + " temp file(s) of " + written.string() +
				   " left by an interrupted write");
	std::error_code ec;
	const tilt::backend *b = link_.backend();
	if (!b || !std::filesystem::exists(path, ec)) {
		apply({});
		log_info("No stored calibration at " + path.string() + ": running uncalibrated");
		return;
	}
	const auto &info = b->info();
	const auto refuse = [&](const std::string &why, const tilt::calibration *cal) {
		// Running uncalibrated says so in Accuracy; the file stays for the part
		// it belongs to (or for whoever wants to see what is wrong with it).
		apply({});
		refusal_ = why;
		const log_field f[] = {{"TILT_SENSOR", info.model},
				       {"TILT_SENSOR_SERIAL", info.serial},
				       {"TILT_CALIBRATION", path.string()},
				       {"TILT_CALIBRATION_SERIAL", cal ? cal->serial : std::string()}};
		log_message(LOG_ERR, "Refusing the stored calibration " + path.string() + ": " + why +
					     "; running uncalibrated, the file is kept (a Commit moves it aside)",
			    f, cal ? 4 : 3);
	};
	tilt::calibration cal;
	try {
		// The part is judged below, by the same rule, with a message of its own.
		cal = tilt::load_calibration(path, std::nullopt);
	} catch (const tilt::error &e) {
		refuse(e.what(), nullptr);
		return;
	}
	const auto who = check_for_part(cal);
	if (!who.usable()) {
		refuse(who.reason, &cal);
		return;
	}
	apply(cal);
	const log_field f[] = {{"TILT_SENSOR", info.model}, {"TILT_CALIBRATION", path.string()}};
	if (who.verdict == tilt::identity_verdict::unverifiable)
		log_message(LOG_WARNING, "Using the stored calibration " + path.string() + ", but " + who.reason +
						 ": a swapped sensor would go unnoticed",
			    f, 2);
	log_message(LOG_INFO, "Loaded calibration " + calibration_state() + " from " + path.string(), f, 2);
}

void calibration_service::save_and_apply(const tilt::calibration &cal)
{
	const auto path = calibration_path();
	std::filesystem::path aside;
	try {
		std::filesystem::create_directories(path.parent_path());
		// The refused file is kept under another name: a second link to it, so
		// that a store failing below (a full or read-only disk) leaves the state
		// directory, and CalibrationState, as they were.
		if (!refusal_.empty() && std::filesystem::exists(path)) {
			aside = free_aside_path(path);
			std::filesystem::create_hard_link(path, aside);
		}
		tilt::save_calibration(path, cal);
	} catch (const tilt::not_durable_error &e) {
		// On disk now, and what a restart loads: applied, so that the running
		// daemon and the file agree. Only its durability is in doubt.
		log_warning(std::string("Committed, but the commit may not survive a power loss: ") + e.what());
	} catch (const std::exception &e) {
		std::error_code ec;
		if (!aside.empty() && std::filesystem::equivalent(path, aside, ec))
			std::filesystem::remove(aside, ec);
		throw bus_error(error::store_failed, std::string("cannot store the calibration: ") + e.what());
	}
	if (!aside.empty())
		log_notice("Moved the refused calibration file aside to " + aside.string());
	refusal_.clear();
	apply(cal);
	const log_field f[] = {{"TILT_CALIBRATION", path.string()}};
	log_message(LOG_NOTICE, "Committed calibration " + calibration_state() + " to " + path.string(), f, 1);
}

// --- captures -------------------------------------------------------------------

void calibration_service::capture(const std::string &position, unsigned samples,
				  std::unique_ptr<capture_reply> reply)
{
	const tilt::position where = parse_capture_position(position);
	check_capture_samples(samples);
	if (!link_.running())
		throw bus_error(error::no_sensor, std::string("no sensor is running (SensorState is ") +
							 to_string(link_.state()) + ")");
	if (capture_)
		throw bus_error(error::busy, "a capture at " + capture_->position_name() + " is running");
	const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
		std::chrono::duration<double>(cfg_.capture_timeout));
	capture_.emplace(link_.backend()->info(), where, samples, cfg_.stationarity, timeout,
			 progress_interval);
	reply_ = std::move(reply);
	progress_due_ = false;
	log_info("Capture at " + capture_->position_name() + " of " + std::to_string(samples) + " samples started");
}

void calibration_service::after_batch()
{
	if (!capture_)
		return;
	if (progress_due_) {
		progress_due_ = false;
		if (hooks_.progress)
			hooks_.progress(capture_->position_name(), capture_->progress().done,
					capture_->progress().total);
	}
	if (capture_->state() != tilt::capture_state::running)
		finish_capture();
}

void calibration_service::finish_capture()
{
	if (capture_->state() == tilt::capture_state::failed) {
		// A copy: fail_capture() destroys the session that owns the text.
		fail_capture(capture_->failure_error(), capture_->failure());
		return;
	}
	const tilt::capture_result r = capture_->result();
	const std::string name = capture_->position_name();
	auto reply = std::move(reply_);
	capture_.reset();
	captures_.push_back(r);
	log_info("Capture at " + name + " done: " + std::to_string(r.samples) + " samples at " +
		 std::to_string(r.temperature.value()) + " °C");
	if (reply)
		reply->done(name, r, noise_of(r));
	else
		button_zero_calibration(r);
}

void calibration_service::fail_capture(const char *error_name, std::string message)
{
	auto reply = std::move(reply_);
	const std::string name = capture_ ? capture_->position_name() : "";
	capture_.reset();
	log_warning("Capture at " + name + " failed: " + message);
	if (reply)
		reply->failed(error_name, message);
}

void calibration_service::cancel_capture()
{
	if (capture_)
		fail_capture(error::cancelled, "the capture was cancelled");
}

void calibration_service::sensor_lost()
{
	if (capture_)
		fail_capture(error::no_sensor, "the sensor went away during the capture");
}

// --- compute, commit, reset, export, import ----------------------------------------

tilt::calibrate_options calibration_service::options_for(tilt::calibration_method m) const
{
	const auto &info = link_.backend()->info();
	tilt::calibrate_options o;
	o.method = m;
	o.model = info.model;
	o.serial = info.serial;
	o.accel_axes = info.accel_axes;
	return o;
}

std::string calibration_service::compute(const std::string &method)
{
	const auto m = parse_compute_method(method);
	if (!link_.backend())
		throw bus_error(error::no_sensor, "no sensor: a calibration belongs to a part");
	if (captures_.empty())
		throw bus_error(error::not_enough_captures, "no captures taken yet: call Capture first");
	try {
		pending_ = tilt::calibrate(captures_, options_for(m));
	} catch (const tilt::implausible_capture_error &e) {
		throw bus_error(error::implausible_capture, e.what());
	} catch (const tilt::calibration_error &e) {
		throw bus_error(error::not_enough_captures, e.what());
	}
	return tilt::to_json_text(*pending_);
}

std::string calibration_service::inspect() const
{
	try {
		return tilt::to_json_text(pending_ ? *pending_ : active_);
	} catch (const tilt::error &e) {
		throw bus_error(error::invalid_calibration, e.what());
	}
}

void calibration_service::commit()
{
	if (!pending_)
		throw bus_error(error::nothing_pending, "nothing to commit: call Compute or Import first");
	save_and_apply(*pending_);
	pending_.reset();
}

void calibration_service::reset(bool factory)
{
	// The file first: a factory reset that cannot delete it (a read-only state
	// directory) fails with nothing changed, captures and pending included.
	const auto path = calibration_path();
	if (factory) {
		std::error_code ec;
		std::filesystem::remove(path, ec);
		if (ec)
			throw bus_error(error::store_failed, "cannot delete " + path.string() + ": " + ec.message());
	}
	cancel_capture();
	captures_.clear();
	pending_.reset();
	if (!factory)
		return;
	refusal_.clear();
	apply({});
	log_notice("Factory reset: stored calibration deleted, running uncalibrated");
}

std::string calibration_service::export_calibration() const
{
	try {
		return tilt::to_json_text(active_);
	} catch (const tilt::error &e) {
		throw bus_error(error::invalid_calibration, e.what());
	}
}

void calibration_service::import_calibration(const std::string &text)
{
	const tilt::backend *b = link_.backend();
	if (!b)
		throw bus_error(error::no_sensor, "no sensor: an imported calibration is checked against the part");
	tilt::calibration cal;
	try {
		cal = tilt::from_json_text(text, std::nullopt, "imported calibration");
	} catch (const tilt::error &e) {
		throw bus_error(error::invalid_calibration, e.what());
	}
	const auto who = check_for_part(cal);
	if (!who.usable())
		throw bus_error(error::invalid_calibration, "imported calibration: wrong part: " + who.reason);
	if (who.verdict == tilt::identity_verdict::unverifiable)
		log_warning("Imported calibration accepted, but " + who.reason);
	pending_ = std::move(cal);
}

void calibration_service::button_zero_calibration(const tilt::capture_result &level)
{
	// The button means "the vehicle stands level now": a zero calibration from
	// this one capture replaces the active one, as Compute("zero") + Commit.
	try {
		save_and_apply(tilt::calibrate({level}, options_for(tilt::calibration_method::zero)));
		log_notice("Button: level zero calibration committed");
	} catch (const std::exception &e) {
		log_error(std::string("Button: zero calibration failed: ") + e.what());
	}
}

} // namespace tiltd
