// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1.Measure(d accuracy_deg, u timeout_s): the callers waiting for a
// reading at least that accurate. Each call is a measure_session fed from the
// sample path; the reply (pitch, roll, accuracy, temperature, samples) or the
// named error goes out asynchronously when it ends, so the event loop never
// blocks and any number of callers (up to max_callers) wait side by side. Each
// caller gets MeasureProgress signals addressed to it alone. A caller that
// leaves the bus is forgotten (sd_bus_track); a deadline is kept by a timer even
// when no sample arrives.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "measure_session.hpp"
#include "sd_handles.hpp"
#include "tilt/calibration.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/sample.hpp"

namespace tiltd {

// What a new measurement copies from tiltd: its pipeline (configuration and
// calibration; null while no sensor runs) and the sample rate.
struct measure_source {
	std::function<const tilt::pipeline *()> pipeline;
	std::function<double()> sample_rate;
};

class measure_service {
public:
	// Calls waiting at once; one more is refused Busy (each holds a mean of
	// up to rate × timeout samples).
	static constexpr std::size_t max_callers = 16;

	measure_service() = default;
	// Callers still waiting are answered Cancelled.
	~measure_service();
	measure_service(const measure_service &) = delete;
	measure_service &operator=(const measure_service &) = delete;

	// The loop's timer source for deadlines; before any call.
	void attach(sd_event *event, measure_source source);
	// Continuous motion that fails a measurement (s): the capture timeout.
	void set_motion_limit(double seconds) { motion_limit_s_ = seconds; }

	// The method: checks the arguments and the sensor (throws bus_error), then
	// keeps `call` to answer later.
	void start(sd_bus_message *call, double accuracy_deg, std::uint32_t timeout_s);

	// --- from the sample path ------------------------------------------------
	void push(const tilt::sample &s)
	{
		for (auto &c : callers_)
			c->session.push(s);
	}
	// After each batch: judge, answer those that ended, send progress.
	void after_batch();
	// The sensor went: every caller is answered NoSensor.
	void sensor_lost();
	// The active calibration changed: each mean restarts under it.
	void set_calibration(const tilt::calibration &cal);

	[[nodiscard]] std::size_t waiting() const { return callers_.size(); }

private:
	struct track_deleter {
		void operator()(sd_bus_track *t) const { sd_bus_track_unref(t); }
	};
	struct caller {
		measure_service *service;
		measure_session session;
		message_ptr call;
		std::unique_ptr<sd_bus_track, track_deleter> track;
		std::chrono::nanoseconds last_progress{};
	};

	static int on_timer(sd_event_source *s, uint64_t usec, void *userdata);
	static int on_caller_gone(sd_bus_track *track, void *userdata);

	void judge(std::chrono::nanoseconds now);
	void answer(caller &c);
	void answer_all(const char *error_name, const std::string &message);
	void progress(caller &c, std::chrono::nanoseconds now);
	void forget(const caller *c);
	void arm_timer();
	[[nodiscard]] std::chrono::nanoseconds now() const;

	sd_event *event_ = nullptr;
	source_ptr timer_;
	measure_source source_;
	double motion_limit_s_ = 10.0;
	std::vector<std::unique_ptr<caller>> callers_;
};

} // namespace tiltd
