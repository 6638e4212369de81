// SPDX-License-Identifier: MIT
// The link to the sensor: opens the backend the settings name, reads its
// samples, notices loss, faults and stalls, reconnects, paces a replayed file and
// maps sample time to wall-clock time. It owns no event source: the manager
// polls what poll_fd()/pacing() ask for and calls in, so the link is tested
// without a loop or a bus.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "config.hpp"
#include "tilt/backend.hpp"
#include "tilt/calibration.hpp"

namespace tiltd {

// SensorState: the only place its D-Bus strings are spelled is to_string().
enum class sensor_state {
	no_sensor, // none found, lost, or the source ended; retried every second
	running,   // samples flow
	fault,     // reading failed (a driver error), reopened every second; or
		   // stalled: open, but no sample for a liveness period
};
[[nodiscard]] const char *to_string(sensor_state s);

// Builds the backend the settings ask for; throws tilt::error when it cannot.
using backend_factory = std::function<std::unique_ptr<tilt::backend>(const settings &)>;
[[nodiscard]] std::unique_ptr<tilt::backend> make_backend(const settings &s);

// How the manager wakes the link up while it runs.
enum class pacing {
	poll_fd,      // POLLIN on poll_fd()
	batch_clock,  // a timer, every batch_interval(): see tilt::backend
	timer,        // a file with a rate and no clock: a periodic timer, see owed()
	always_ready, // as fast as the loop allows
};

// What one read() did.
struct read_result {
	std::size_t samples = 0;
	bool stopped = false; // the link is no longer running; state() says why
	bool resumed = false; // the first samples after a stall
};

class sensor_link {
public:
	explicit sensor_link(backend_factory factory = make_backend) : factory_(std::move(factory)) {}

	// Builds a backend for `s` (dropping any previous one). True when it runs; a
	// failure is logged once per outage and leaves no_sensor.
	bool open(const settings &s);
	// After a loss: the same backend finds its device again. Without a backend,
	// open() instead. True when it runs.
	bool reconnect(const settings &s);

	// Reads at most `max` samples into `sink`; a loss, the end of the source or a
	// read error stops the link (logged, state() tells which).
	read_result read(const tilt::sample_sink &sink, std::size_t max);

	// Liveness: true when no sample arrived since the previous call.
	[[nodiscard]] bool stalled();
	// The manager found no sample for a liveness period even after reading:
	// SensorState shows fault until samples come again (logged both ways).
	// The backend stays open. True when the stall is new.
	bool mark_stalled();

	// pacing::timer: the samples the file's rate owes since the previous call.
	[[nodiscard]] std::size_t owed(std::chrono::nanoseconds now, std::size_t max);

	// Sample time as µs since the epoch; the offset is fixed by the first sample
	// after each (re)connect. 0 before any sample.
	[[nodiscard]] std::uint64_t to_realtime_us(std::chrono::nanoseconds sample_time) const;

	// What SensorState shows: fault while stalled.
	[[nodiscard]] sensor_state state() const
	{
		return stalled_ && state_ == sensor_state::running ? sensor_state::fault : state_;
	}
	// Open and read from, stalled or not.
	[[nodiscard]] bool running() const { return state_ == sensor_state::running; }
	[[nodiscard]] bool delivering() const { return running() && !stalled_; }
	[[nodiscard]] tilt::backend *backend() const { return backend_.get(); }
	[[nodiscard]] pacing wakeup() const { return pacing_; }
	[[nodiscard]] int poll_fd() const { return backend_ ? backend_->poll_fd() : -1; }
	// pacing::batch_clock: the time between reads.
	[[nodiscard]] std::chrono::microseconds batch_interval() const
	{
		return backend_ ? backend_->batch_interval() : std::chrono::microseconds{};
	}
	// Sensor: "model serial, description"; empty without a backend.
	[[nodiscard]] std::string description() const;
	// SampleRate: the backend's while running, else 0.
	[[nodiscard]] double sample_rate() const;
	// The sensor's mount matrix (identity without a backend).
	[[nodiscard]] const tilt::matrix3 &mount() const;
	[[nodiscard]] std::uint64_t samples_total() const { return samples_total_; }

private:
	void started(const settings &s);

	backend_factory factory_;
	std::unique_ptr<tilt::backend> backend_;
	sensor_state state_ = sensor_state::no_sensor;
	bool stalled_ = false;
	pacing pacing_ = pacing::always_ready;
	std::uint64_t open_failures_ = 0;
	std::uint64_t samples_total_ = 0;
	std::uint64_t liveness_mark_ = 0;
	double credit_ = 0.0; // pacing::timer: samples owed, fractional
	std::optional<std::chrono::nanoseconds> paced_since_;
	std::optional<std::int64_t> realtime_offset_ns_;
};

} // namespace tiltd
