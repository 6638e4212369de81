// SPDX-License-Identifier: MIT
#include "sensor_link.hpp"

#include <ctime>

#include "log.hpp"
#include "tilt1_api.hpp"
#include "tilt/error.hpp"

namespace tiltd {

namespace {

std::chrono::nanoseconds clock_ns(clockid_t id)
{
	timespec ts{};
	clock_gettime(id, &ts);
	return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

std::string part_of(const tilt::sensor_info &i)
{
	if (i.model.empty())
		return i.serial.empty() ? "unidentified part" : "serial " + i.serial;
	return i.model + (i.serial.empty() ? "" : " " + i.serial);
}

} // namespace

const char *to_string(sensor_state s)
{
	switch (s) {
	case sensor_state::no_sensor:
		return tilt1::sensor_state::no_sensor;
	case sensor_state::running:
		return tilt1::sensor_state::running;
	case sensor_state::fault:
		return tilt1::sensor_state::fault;
	}
	return tilt1::sensor_state::fault;
}

bool sensor_link::open(const settings &s)
{
	backend_.reset();
	try {
		backend_ = factory_(s);
	} catch (const std::exception &e) {
		// Once per outage, not every second.
		if (state_ != sensor_state::no_sensor || open_failures_ == 0)
			log_warning(std::string("No sensor: ") + e.what() + "; retrying every second");
		++open_failures_;
		state_ = sensor_state::no_sensor;
		return false;
	}
	open_failures_ = 0;
	started(s);
	return true;
}

bool sensor_link::reconnect(const settings &s)
{
	if (!backend_)
		return open(s);
	if (!backend_->reconnect())
		return false;
	log_notice("Sensor is back");
	started(s);
	return true;
}

void sensor_link::started(const settings &s)
{
	const auto &info = backend_->info();
	if (backend_->poll_fd() >= 0)
		pacing_ = backend_->batch_interval() > std::chrono::microseconds(0) ? pacing::batch_clock
										 : pacing::poll_fd;
	else if (s.backend == backend_kind::replay && s.replay_paced && info.sample_rate_hz > 0.0)
		pacing_ = pacing::timer;
	else
		pacing_ = pacing::always_ready;
	credit_ = 0.0;
	paced_since_.reset();
	realtime_offset_ns_.reset();
	liveness_mark_ = samples_total_;
	state_ = sensor_state::running;
	stalled_ = false;
	const std::string part = part_of(info);
	const log_field f[] = {{"TILT_SENSOR", part}, {"TILT_BACKEND", to_string(s.backend)}};
	log_message(LOG_INFO, "Sensor " + part + " running: " + info.description + ", " +
				      std::to_string(info.sample_rate_hz) + " Hz",
		    f, 2);
}

read_result sensor_link::read(const tilt::sample_sink &sink, std::size_t max)
{
	read_result r;
	if (!running())
		return r;
	// Counts, and fixes the wall-clock offset on the first sample.
	const tilt::sample_sink counted = [&](const tilt::sample &smp) {
		++r.samples;
		if (!realtime_offset_ns_) {
			// IIO stamps with CLOCK_MONOTONIC; simulated and replayed time
			// counts from the start, so it is anchored to now.
			const auto mono = clock_ns(CLOCK_MONOTONIC);
			const auto real = clock_ns(CLOCK_REALTIME);
			const auto diff = mono - smp.time;
			const bool monotonic =
				diff > std::chrono::nanoseconds(0) && diff < std::chrono::seconds(10);
			realtime_offset_ns_ = monotonic ? (real - mono).count() : (real - smp.time).count();
		}
		sink(smp);
	};
	tilt::read_status st = tilt::read_status::ok;
	try {
		st = backend_->read(counted, max);
	} catch (const tilt::error &e) {
		samples_total_ += r.samples;
		log_warning(std::string("Sensor fault: ") + e.what() + "; reopening");
		state_ = sensor_state::fault;
		r.stopped = true;
		return r;
	}
	samples_total_ += r.samples;
	if (stalled_ && r.samples > 0) {
		stalled_ = false;
		r.resumed = true;
		log_notice("Sensor delivers samples again");
	}
	if (st == tilt::read_status::device_lost) {
		const log_field f[] = {{"TILT_SENSOR", backend_->info().model}};
		log_message(LOG_WARNING, "Sensor lost; waiting for it to come back", f, 1);
		state_ = sensor_state::no_sensor;
		r.stopped = true;
	} else if (st == tilt::read_status::end_of_data) {
		log_notice("End of the sample source: " + backend_->info().description);
		state_ = sensor_state::no_sensor;
		r.stopped = true;
	}
	return r;
}

bool sensor_link::stalled()
{
	const bool none = samples_total_ == liveness_mark_;
	liveness_mark_ = samples_total_;
	return none;
}

bool sensor_link::mark_stalled()
{
	if (stalled_ || !running())
		return false;
	stalled_ = true;
	const log_field f[] = {{"TILT_SENSOR", backend_->info().model}};
	log_message(LOG_WARNING, "Sensor stalled: no samples; waiting for them", f, 1);
	return true;
}

std::size_t sensor_link::owed(std::chrono::nanoseconds now, std::size_t max)
{
	if (!backend_)
		return 0;
	if (paced_since_)
		credit_ += backend_->info().sample_rate_hz *
			   std::chrono::duration<double>(now - *paced_since_).count();
	paced_since_ = now;
	const std::size_t want =
		credit_ > static_cast<double>(max) ? max : static_cast<std::size_t>(credit_);
	credit_ -= static_cast<double>(want);
	return want;
}

std::uint64_t sensor_link::to_realtime_us(std::chrono::nanoseconds sample_time) const
{
	const std::int64_t ns = sample_time.count() + realtime_offset_ns_.value_or(0);
	return ns > 0 ? static_cast<std::uint64_t>(ns / 1000) : 0;
}

std::string sensor_link::description() const
{
	if (!backend_)
		return {};
	const auto &i = backend_->info();
	return part_of(i) + ", " + i.description;
}

double sensor_link::sample_rate() const
{
	return backend_ && running() ? backend_->info().sample_rate_hz : 0.0;
}

const tilt::matrix3 &sensor_link::mount() const
{
	return backend_ ? backend_->info().mount : tilt::identity3;
}

} // namespace tiltd
