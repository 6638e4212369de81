// SPDX-License-Identifier: MIT
// One Measure call in progress: "a reading at least this accurate". It runs a
// pipeline of its own beside tiltd's — the same configuration and calibration,
// but a running mean that keeps growing while the part stays at rest (up to what
// the timeout allows at the sample rate), so the noise term of the Accuracy falls
// as 1/√n until the requested bound is met. Motion restarts the mean, as it does
// in tiltd's pipeline. The Accuracy is always the pipeline's own.
//
// The session ends
//   reached               a stationary reading of at least min_samples with
//                         Accuracy ≤ the bound;
//   AccuracyUnreachable   the bound is below what the part can reach at rest
//                         with the longest mean the pipeline keeps (the message
//                         says what it can reach);
//   NotStationary         motion lasted the motion limit without a pause, or the
//                         part never stood still long enough before the deadline;
//   MeasureTimedOut       the deadline passed at rest (the best reached is named).
// Pure: the clock is passed in, so it is tested without a bus or a sensor.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "tilt/calibration.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/reading.hpp"
#include "tilt/sample.hpp"

namespace tiltd {

// A Measure's arguments, checked (parse_measure_request).
struct measure_request {
	double accuracy_deg = 1.0;
	std::chrono::nanoseconds timeout{std::chrono::seconds(10)};
	// Continuous motion this long fails the measurement (the capture timeout).
	std::chrono::nanoseconds motion_limit{std::chrono::seconds(10)};
};

inline constexpr double measure_accuracy_max_deg = 90.0;
inline constexpr std::uint32_t measure_timeout_max_s = 3600;
// A reading is judged only from a mean of at least this many samples: below it
// the measured noise, and so the Accuracy, is not yet worth much.
inline constexpr std::size_t measure_min_samples = 100;

// Throws bus_error InvalidArgument naming the argument: accuracy_deg must be
// finite, > 0 and ≤ 90; timeout_s 1..3600.
[[nodiscard]] measure_request parse_measure_request(double accuracy_deg, std::uint32_t timeout_s,
						    double motion_limit_s);

enum class measure_state { running, reached, failed };

class measure_session {
public:
	// `main`: tiltd's pipeline configuration (mount, stationarity, accuracy
	// model); `sample_rate_hz` sizes the mean (0: unknown, the longest).
	measure_session(const tilt::pipeline_config &main, const tilt::calibration &cal,
			double sample_rate_hz, const measure_request &request,
			std::chrono::nanoseconds now);

	// The hot path: one sample into the session's pipeline.
	void push(const tilt::sample &s) { pipeline_.push(s); }

	// Judges the newest reading and the clock (after a batch of samples, or at
	// the deadline with none); returns state().
	measure_state update(std::chrono::nanoseconds now);

	// tiltd's calibration changed: the mean restarts under the new one.
	void set_calibration(const tilt::calibration &cal) { pipeline_.set_calibration(cal); }
	// tiltd's in-service offset correction (applied to the mean, which goes on).
	void set_offset_correction(const tilt::offset_correction &c) { pipeline_.set_offset_correction(c); }

	[[nodiscard]] measure_state state() const { return state_; }
	// The reading that met the bound (reached), else the newest one judged.
	[[nodiscard]] const tilt::reading &reading() const { return reading_; }
	// Why it failed and the D-Bus error that says so (empty and nullptr unless failed).
	[[nodiscard]] const std::string &failure() const { return failure_; }
	[[nodiscard]] const char *failure_error() const { return failure_error_; }
	[[nodiscard]] const measure_request &request() const { return request_; }
	[[nodiscard]] std::chrono::nanoseconds deadline() const { return deadline_; }
	// The longest mean this session keeps (samples).
	[[nodiscard]] std::size_t window() const { return pipeline_.config().average_n; }
	// The smallest Accuracy reachable at rest here (degrees), NaN until judged.
	[[nodiscard]] double reachable() const { return reachable_; }

private:
	void fail(const char *error_name, std::string message);
	[[nodiscard]] double reachable_now(const tilt::reading &r) const;

	measure_request request_;
	tilt::pipeline pipeline_;
	std::chrono::nanoseconds start_;
	std::chrono::nanoseconds deadline_;
	measure_state state_ = measure_state::running;
	tilt::reading reading_;
	tilt::reading best_; // the most accurate stationary reading judged
	bool rested_ = false;  // a stationary mean of min_samples was seen
	bool moving_ = false;
	std::chrono::nanoseconds moving_since_{};
	double reachable_;
	std::string failure_;
	const char *failure_error_ = nullptr;
};

} // namespace tiltd
