// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1.Calibration without the bus: the captures of this session, the
// pending calibration, the active one and its file <state_dir>/calibration.json,
// and the level button's zero calibration. Methods throw bus_error carrying the
// D-Bus error name; a Capture answers later through its capture_reply. The
// manager feeds it samples and applies what it reports through the hooks.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "capture_session.hpp"
#include "sensor_link.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/calibration.hpp"
#include "tilt/capture.hpp"
#include "tilt/part_identity.hpp"

namespace tiltd {

// The caller of one Capture, waiting for its answer.
class capture_reply {
public:
	virtual ~capture_reply() = default;
	virtual void done(const std::string &position, const tilt::capture_result &r, double noise_mg) = 0;
	virtual void failed(const char *error_name, const std::string &message) = 0;
};

struct calibration_hooks {
	// The active calibration changed (commit, reset, load, button).
	std::function<void(const tilt::calibration &)> applied;
	// CaptureProgress is due: position, samples done, samples wanted.
	std::function<void(const std::string &, std::size_t, std::size_t)> progress;
};

struct calibration_settings {
	std::string state_dir = "/var/lib/tiltd";
	double capture_timeout = 10.0; // s of motion before NotStationary
	tilt::stationarity_config stationarity{};
};

// The RMS over the accelerometer axes of a capture's noise, mg (Captures, Capture).
[[nodiscard]] double noise_of(const tilt::capture_result &r);

class calibration_service {
public:
	calibration_service(const sensor_link &link, calibration_hooks hooks);
	// A capture still waiting is answered Cancelled.
	~calibration_service();
	calibration_service(const calibration_service &) = delete;
	calibration_service &operator=(const calibration_service &) = delete;

	void configure(const calibration_settings &s) { cfg_ = s; }

	// The stored calibration of the part now on the link. Uncalibrated without
	// one, and when the file is refused — damaged, or of another part by the
	// rule of tilt/part_identity.hpp: then CalibrationState is "refused: <why>",
	// the journal says why, and the file is kept (moved aside on Commit, to
	// <file>.refused or the next free .refused.N). A calibration that cannot be
	// verified (neither part nor calibration has a serial) is applied with a
	// warning.
	void load();

	// --- the methods ------------------------------------------------------
	// `reply` empty: the level button, whose capture becomes a zero calibration.
	void capture(const std::string &position, unsigned samples, std::unique_ptr<capture_reply> reply);
	void cancel_capture();
	[[nodiscard]] std::string compute(const std::string &method);
	[[nodiscard]] std::string inspect() const;
	void commit();
	void reset(bool factory);
	[[nodiscard]] std::string export_calibration() const;
	void import_calibration(const std::string &text);

	// --- from the sample path ------------------------------------------------
	void push(const tilt::sample &s, std::chrono::nanoseconds now)
	{
		if (capture_)
			progress_due_ = capture_->push(s, now).progress_due || progress_due_;
	}
	// After each batch: progress, and the answer of a capture that ended.
	void after_batch();
	// The sensor went: a capture in progress fails with NoSensor.
	void sensor_lost();

	// --- properties -----------------------------------------------------------
	[[nodiscard]] const tilt::calibration &active() const { return active_; }
	// "uncalibrated", the steps ("flip+temp-offset"), or "refused: <why>".
	[[nodiscard]] std::string calibration_state() const;
	// The active calibration is proven this part's (the same serial), or there
	// is none: what the Accuracy may credit (pipeline_config::part_identified).
	[[nodiscard]] bool verified() const;
	[[nodiscard]] const std::vector<tilt::capture_result> &captures() const { return captures_; }
	[[nodiscard]] bool capturing() const { return capture_.has_value(); }
	[[nodiscard]] bool pending() const { return pending_.has_value(); }
	[[nodiscard]] std::filesystem::path calibration_path() const;

private:
	void finish_capture();
	void fail_capture(const char *error_name, std::string message);
	void button_zero_calibration(const tilt::capture_result &level);
	void save_and_apply(const tilt::calibration &cal);
	void apply(const tilt::calibration &cal);
	// The identity rule and the axis count, against the part on the link.
	[[nodiscard]] tilt::identity_check check_for_part(const tilt::calibration &cal) const;
	[[nodiscard]] tilt::calibrate_options options_for(tilt::calibration_method m) const;

	const sensor_link &link_;
	calibration_hooks hooks_;
	calibration_settings cfg_;
	tilt::calibration active_;
	std::optional<capture_session> capture_;
	std::unique_ptr<capture_reply> reply_; // empty for a button capture
	bool progress_due_ = false;
	std::vector<tilt::capture_result> captures_;
	std::optional<tilt::calibration> pending_;
	std::string refusal_; // why the stored file is not applied; empty when it is
};

} // namespace tiltd
