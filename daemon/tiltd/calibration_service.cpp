// SPDX-License-Identifier: MIT
#include "calibration_service.hpp"

#include <cmath>
#include <system_error>

#include "arguments.hpp"
#include "bus_errors.hpp"
#include "log.hpp"
#include "tilt/error.hpp"
#include "tilt/orientation_check.hpp"
#include "tilt/store.hpp"

namespace tiltd {

namespace {
constexpr auto progress_interval = std::chrono::milliseconds(100);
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

std::string calibration_service::calibration_state() const { return tilt::steps_to_string(active_.steps); }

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

void calibration_service::load()
{
	const auto path = calibration_path();
	stored_file_refused_ = false;
	std::error_code ec;
	const tilt::backend *b = link_.backend();
	if (!b || !std::filesystem::exists(path, ec)) {
		apply({});
		log_info("No stored calibration at " + path.string() + ": running uncalibrated");
		return;
	}
	const auto &info = b->info();
	const log_field f[] = {{"TILT_SENSOR", info.model}, {"TILT_CALIBRATION", path.string()}};
	try {
		apply(tilt::load_calibration(path, info.model, info.serial));
		log_message(LOG_INFO, "Loaded calibration " + calibration_state() + " from " + path.string(), f, 2);
	} catch (const tilt::error &e) {
		apply({});
		stored_file_refused_ = true;
		log_message(LOG_ERR, std::string("Refusing the stored calibration: ") + e.what() +
					     "; running uncalibrated, the file is kept (a Commit moves it aside)",
			    f, 2);
	}
}

void calibration_service::save_and_apply(const tilt::calibration &cal)
{
	const auto path = calibration_path();
	try {
		std::filesystem::create_directories(path.parent_path());
		if (stored_file_refused_) {
			auto aside = path;
			aside += ".refused";
			std::filesystem::rename(path, aside);
			log_notice("Moved the refused calibration file aside to " + aside.string());
			stored_file_refused_ = false;
		}
		tilt::save_calibration(path, cal);
	} catch (const std::exception &e) {
		throw bus_error(error::store_failed, std::string("cannot store the calibration: ") + e.what());
	}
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
	cancel_capture();
	captures_.clear();
	pending_.reset();
	if (!factory)
		return;
	const auto path = calibration_path();
	std::error_code ec;
	std::filesystem::remove(path, ec);
	if (ec)
		throw bus_error(error::store_failed, "cannot delete " + path.string() + ": " + ec.message());
	stored_file_refused_ = false;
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
	try {
		pending_ = tilt::from_json_text(text, {b->info().model, b->info().serial},
						"imported calibration");
	} catch (const tilt::error &e) {
		throw bus_error(error::invalid_calibration, e.what());
	}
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
