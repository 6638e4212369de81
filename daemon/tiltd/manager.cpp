// SPDX-License-Identifier: MIT
#include "manager.hpp"

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>
#include <system_error>

#include <systemd/sd-daemon.h>

#include "arguments.hpp"
#include "bus.hpp"
#include "bus_errors.hpp"
#include "log.hpp"
#include "tilt/error.hpp"
#include "tilt/iio_backend.hpp"
#include "tilt/store.hpp"

namespace tiltd {

namespace {

// At most this many samples per wakeup: a replay or a backlog after a stall
// cannot starve the bus. At 1 kHz a wakeup normally carries 100 samples (the
// dummy) or ~50 (the IIO backend's default watermark).
constexpr std::size_t max_batch = 4096;
constexpr auto reconnect_interval = std::chrono::seconds(1);
constexpr auto progress_interval = std::chrono::milliseconds(100);
constexpr auto replay_tick = std::chrono::milliseconds(20);

std::string errno_text(int r) { return std::strerror(r < 0 ? -r : r); }

void check(int r, const char *what)
{
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), what);
}

std::chrono::nanoseconds clock_ns(clockid_t id)
{
	timespec ts{};
	clock_gettime(id, &ts);
	return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

double noise_of(const tilt::capture_result &r)
{
	double sum = 0.0;
	const unsigned n = r.accel_axes < 3 ? r.accel_axes : 3;
	for (unsigned i = 0; i < n; ++i)
		sum += r.noise_rms[i].value() * r.noise_rms[i].value();
	return n ? std::sqrt(sum / n) : 0.0;
}

// Every callback funnels through here: nothing may cross into sd-event.
template <class F>
int guarded(const char *what, F &&f) noexcept
{
	try {
		f();
	} catch (const std::exception &e) {
		log_error(std::string(what) + ": " + e.what());
	} catch (...) {
		log_error(std::string(what) + ": unknown error");
	}
	return 0;
}

} // namespace

// The C trampolines, one per source kind.
struct manager_callbacks {
	static int samples(sd_event_source *, int, uint32_t, void *u)
	{
		return guarded("Failed to read samples", [u] { static_cast<manager *>(u)->on_samples_ready(); });
	}
	static int samples_timer(sd_event_source *, uint64_t, void *u)
	{
		return guarded("Failed to read samples", [u] { static_cast<manager *>(u)->on_samples_ready(); });
	}
	static int samples_defer(sd_event_source *, void *u)
	{
		return guarded("Failed to read samples", [u] { static_cast<manager *>(u)->on_samples_ready(); });
	}
	static int emit(sd_event_source *, void *u)
	{
		return guarded("Failed to emit PropertiesChanged", [u] { static_cast<manager *>(u)->on_emit(); });
	}
	static int reconnect(sd_event_source *, uint64_t, void *u)
	{
		return guarded("Failed to reconnect", [u] { static_cast<manager *>(u)->on_reconnect(); });
	}
	static int button(sd_event_source *, int, uint32_t, void *u)
	{
		return guarded("Failed to handle the button", [u] { static_cast<manager *>(u)->on_button(); });
	}
	static int hangup(sd_event_source *, const struct signalfd_siginfo *, void *u)
	{
		return guarded("Failed to reload", [u] { static_cast<manager *>(u)->on_reload(); });
	}
	static int steer(sd_event_source *, const struct signalfd_siginfo *si, void *u)
	{
		return guarded("Failed to move the simulated part", [u, si] {
			static_cast<manager *>(u)->on_steer(si->ssi_signo == SIGUSR2);
		});
	}
};

manager::manager(startup s, backend_factory factory)
	: startup_(std::move(s)), cfg_(startup_.initial), factory_(std::move(factory))
{
	sink_ = [this](const tilt::sample &smp) { on_sample(smp); };
	policy_.set_deadbands({cfg_.deadband, 0.05, 0.05});
	alarm_.set_thresholds(cfg_.alarm.angle, cfg_.alarm.hysteresis);

	sd_event *e = nullptr;
	check(sd_event_default(&e), "Failed to allocate the event loop");
	event_.reset(e);

	// sd-event delivers signals through a signalfd: they must be blocked.
	sigset_t mask;
	sigemptyset(&mask);
	sigaddset(&mask, SIGTERM);
	sigaddset(&mask, SIGINT);
	sigaddset(&mask, SIGHUP);
	sigaddset(&mask, SIGUSR1);
	sigaddset(&mask, SIGUSR2);
	sigprocmask(SIG_BLOCK, &mask, nullptr);
	for (int sig : {SIGTERM, SIGINT}) {
		sd_event_source *src = nullptr;
		check(sd_event_add_signal(e, &src, sig, nullptr, nullptr), "Failed to watch signals");
		signal_sources_.emplace_back(src);
	}
	{
		sd_event_source *src = nullptr;
		check(sd_event_add_signal(e, &src, SIGHUP, manager_callbacks::hangup, this),
		      "Failed to watch SIGHUP");
		signal_sources_.emplace_back(src);
	}
	for (int sig : {SIGUSR1, SIGUSR2}) {
		sd_event_source *src = nullptr;
		check(sd_event_add_signal(e, &src, sig, manager_callbacks::steer, this),
		      "Failed to watch SIGUSR1/SIGUSR2");
		signal_sources_.emplace_back(src);
	}

	sd_bus *b = nullptr;
	switch (startup_.bus) {
	case bus_kind::system:
		check(sd_bus_open_system(&b), "Failed to connect to the system bus");
		break;
	case bus_kind::session:
		check(sd_bus_open_user(&b), "Failed to connect to the session bus");
		break;
	case bus_kind::address:
		check(sd_bus_new(&b), "Failed to allocate a bus");
		bus_.reset(b);
		check(sd_bus_set_address(b, startup_.bus_address.c_str()), "Invalid bus address");
		check(sd_bus_set_bus_client(b, 1), "Failed to set up the bus client");
		check(sd_bus_start(b), "Failed to connect to the bus");
		b = bus_.release();
		break;
	}
	bus_.reset(b);
	check(sd_bus_set_exit_on_disconnect(b, 1), "Failed to set exit on disconnect");
	check(sd_bus_attach_event(b, e, SD_EVENT_PRIORITY_NORMAL), "Failed to attach the bus");

	sd_event_source *src = nullptr;
	check(sd_event_add_defer(e, &src, manager_callbacks::emit, this), "Failed to add the emitter");
	emit_source_.reset(src);
	sd_event_source_set_enabled(src, SD_EVENT_OFF);
	check(sd_event_add_time(e, &src, CLOCK_MONOTONIC, 0, 1000, manager_callbacks::reconnect, this),
	      "Failed to add the reconnect timer");
	reconnect_source_.reset(src);
	sd_event_source_set_enabled(src, SD_EVENT_OFF);

	if (sd_watchdog_enabled(0, &watchdog_usec_) <= 0)
		watchdog_usec_ = 0;

	add_bus_objects(*this, slots_);
	setup_gpio();
	open_backend();

	const int r = sd_bus_request_name(b, bus_name, 0);
	check(r, "Failed to acquire the bus name org.tiltd.Tilt1");
}

manager::~manager()
{
	if (capture_reply_)
		sd_bus_reply_method_errorf(capture_reply_.get(), error_cancelled,
					   "tiltd is stopping");
	detach_backend();
}

std::chrono::nanoseconds manager::now() const
{
	std::uint64_t usec = 0;
	if (sd_event_now(event_.get(), CLOCK_MONOTONIC, &usec) < 0)
		return clock_ns(CLOCK_MONOTONIC);
	return std::chrono::microseconds(usec);
}

int manager::run()
{
	notify_status();
	sd_notify(0, "READY=1");
	const int r = sd_event_loop(event_.get());
	sd_notify(0, "STOPPING=1\nSTATUS=Stopping");
	log_info("Stopping");
	if (r < 0) {
		log_error("Event loop failed: " + errno_text(r));
		return 1;
	}
	return 0;
}

// --- backend -----------------------------------------------------------------

void manager::open_backend()
{
	try {
		backend_ = factory_(cfg_);
		steering_.reset();
		if (cfg_.backend == backend_kind::dummy)
			steering_.emplace(parse_dummy_steps(cfg_.dummy_scenario));
	} catch (const std::exception &e) {
		if (sensor_state_ != "no-sensor" || read_failures_ == 0)
			log_warning(std::string("No sensor: ") + e.what() + "; retrying every second");
		++read_failures_;
		lose_backend({}, "no-sensor");
		return;
	}
	read_failures_ = 0;
	attach_backend();
}

void manager::attach_backend()
{
	const auto &info = backend_->info();
	mount_ = tilt::identity3;
	if (const auto *iio = dynamic_cast<const tilt::iio_backend *>(backend_.get()))
		mount_ = iio->mount_matrix();
	realtime_offset_ns_.reset();
	load_stored_calibration();
	build_pipeline();
	policy_.reset();
	live_ = {};

	sd_event_source *src = nullptr;
	paced_by_timer_ = false;
	const int fd = backend_->poll_fd();
	if (fd >= 0) {
		check(sd_event_add_io(event_.get(), &src, fd, EPOLLIN, manager_callbacks::samples, this),
		      "Failed to watch the sensor");
	} else if (cfg_.backend == backend_kind::replay && cfg_.replay_paced &&
		   info.sample_rate_hz > 0.0) {
		// A file has no clock: a timer releases the samples the file's rate
		// owes since the last tick.
		check(sd_event_add_time_relative(event_.get(), &src, CLOCK_MONOTONIC, 0, 1000,
						 manager_callbacks::samples_timer, this),
		      "Failed to add the replay timer");
		sd_event_source_set_enabled(src, SD_EVENT_ONESHOT);
		paced_by_timer_ = true;
		replay_credit_ = 0.0;
		replay_last_ = now();
	} else {
		// Unpaced: as fast as allowed, one batch per loop iteration, below the
		// bus and signals so they are still served.
		check(sd_event_add_defer(event_.get(), &src, manager_callbacks::samples_defer, this),
		      "Failed to add the replay source");
		sd_event_source_set_priority(src, SD_EVENT_PRIORITY_IDLE);
		sd_event_source_set_enabled(src, SD_EVENT_ON);
	}
	sample_source_.reset(src);
	// While running, the reconnect timer becomes the liveness check.
	liveness_mark_ = samples_total_;
	sd_event_source_set_time_relative(reconnect_source_.get(),
					  std::chrono::microseconds(reconnect_interval).count());
	sd_event_source_set_enabled(reconnect_source_.get(), SD_EVENT_ONESHOT);
	set_sensor_state("running");
	const std::string sensor = info.model + (info.serial.empty() ? "" : " " + info.serial);
	const log_field f[] = {{"TILT_SENSOR", sensor}, {"TILT_BACKEND", to_string(cfg_.backend)}};
	log_message(LOG_INFO, "Sensor " + sensor + " running: " + info.description + ", " +
				      std::to_string(info.sample_rate_hz) + " Hz",
		    f, 2);
	mark(prop_sensor | prop_sample_rate | prop_calibration_state);
}

void manager::detach_backend() { sample_source_.reset(); }

void manager::lose_backend(const std::string &why, const char *state)
{
	detach_backend();
	if (!why.empty())
		log_warning(why);
	if (capture_)
		fail_capture(error_no_sensor, "the sensor went away during the capture");
	set_sensor_state(state);
	live_ = {};
	policy_.reset();
	mark(policy_.update(live_) | prop_sensor | prop_sample_rate);
	if (alarm_line_)
		alarm_line_->set(false);
	if (cfg_.backend != backend_kind::replay) {
		sd_event_source_set_time_relative(reconnect_source_.get(),
						  std::chrono::microseconds(reconnect_interval).count());
		sd_event_source_set_enabled(reconnect_source_.get(), SD_EVENT_ONESHOT);
	}
}

void manager::on_reconnect()
{
	if (backend_ && sample_source_) {
		// Running. An unbound IIO device never wakes its buffer's poll fd (the
		// core reports no events once the device is gone), so a second without
		// samples makes us read on our own: the read reports the loss. A sensor
		// that is only stalled reads nothing and starves the watchdog.
		const bool stalled = samples_total_ == liveness_mark_;
		liveness_mark_ = samples_total_;
		if (stalled)
			on_samples_ready();
		if (sample_source_) {
			sd_event_source_set_time_relative(
				reconnect_source_.get(),
				std::chrono::microseconds(reconnect_interval).count());
			sd_event_source_set_enabled(reconnect_source_.get(), SD_EVENT_ONESHOT);
		}
		return;
	}
	// Waiting for a sensor is a state, not a hang: the loop is alive, so the
	// watchdog is fed here too. Only a running sensor that stops delivering
	// starves it.
	ping_watchdog(now());
	if (!backend_) {
		open_backend();
	} else if (backend_->reconnect()) {
		log_notice("Sensor is back");
		attach_backend();
	} else {
		lose_backend({}, sensor_state_ == "fault" ? "fault" : "no-sensor");
	}
	notify_status();
}

void manager::on_samples_ready()
{
	if (!backend_)
		return;
	std::size_t want = max_batch;
	if (paced_by_timer_) {
		const auto t = now();
		replay_credit_ += backend_->info().sample_rate_hz *
				  std::chrono::duration<double>(t - replay_last_).count();
		replay_last_ = t;
		want = replay_credit_ > static_cast<double>(max_batch)
			       ? max_batch
			       : static_cast<std::size_t>(replay_credit_);
		replay_credit_ -= static_cast<double>(want);
		sd_event_source_set_time_relative(sample_source_.get(),
						  std::chrono::microseconds(replay_tick).count());
		sd_event_source_set_enabled(sample_source_.get(), SD_EVENT_ONESHOT);
	}

	const std::uint64_t before = samples_total_;
	tilt::read_status st;
	try {
		st = backend_->read(sink_, want);
	} catch (const tilt::error &e) {
		after_batch(samples_total_ - before);
		lose_backend(std::string("Sensor fault: ") + e.what() + "; reopening", "fault");
		return;
	}
	after_batch(samples_total_ - before);
	if (st == tilt::read_status::device_lost) {
		const log_field f[] = {{"TILT_SENSOR", backend_->info().model}};
		log_message(LOG_WARNING, "Sensor lost; waiting for it to come back", f, 1);
		lose_backend({}, "no-sensor");
		notify_status();
	} else if (st == tilt::read_status::end_of_data) {
		log_notice("End of the sample source: " + backend_->info().description);
		lose_backend({}, "no-sensor");
		notify_status();
	}
}

void manager::on_sample(const tilt::sample &s)
{
	++samples_total_;
	pipeline_->push(s);
	if (capture_) {
		const auto step = capture_->push(s, now());
		capture_progress_due_ = capture_progress_due_ || step.progress_due;
	}
	if (!realtime_offset_ns_) {
		// IIO stamps with CLOCK_MONOTONIC; simulated and replayed time counts
		// from the start, so it is anchored to now.
		const auto mono = clock_ns(CLOCK_MONOTONIC);
		const auto real = clock_ns(CLOCK_REALTIME);
		const auto diff = mono - s.time;
		const bool monotonic = diff > std::chrono::nanoseconds(0) && diff < std::chrono::seconds(10);
		realtime_offset_ns_ = monotonic ? (real - mono).count() : (real - s.time).count();
	}
}

std::uint64_t manager::to_realtime_us(std::chrono::nanoseconds sample_time)
{
	const std::int64_t ns = sample_time.count() + realtime_offset_ns_.value_or(0);
	return ns > 0 ? static_cast<std::uint64_t>(ns / 1000) : 0;
}

void manager::after_batch(std::size_t n)
{
	if (capture_progress_due_ && capture_) {
		capture_progress_due_ = false;
		const auto &p = capture_->progress();
		sd_bus_emit_signal(bus_.get(), object_path, calibration_interface, "CaptureProgress",
				   "suu", capture_->position_name().c_str(),
				   static_cast<std::uint32_t>(p.done), static_cast<std::uint32_t>(p.total));
	}
	if (capture_ && capture_->state() != tilt::capture_state::running)
		finish_capture();
	if (n == 0)
		return;
	const auto t = now();
	ping_watchdog(t);
	if (t < next_publish_)
		return;
	// Publishing rides on the sample wakeups (no timer of its own) on a grid of
	// 1/publish_rate: never two in one period, and no drift from late batches.
	const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(
		std::chrono::duration<double>(1.0 / cfg_.publish_rate));
	next_publish_ = t - next_publish_ < period ? next_publish_ + period : t + period;
	publish_reading();
}

void manager::publish_reading()
{
	// The mean becomes a reading (calibration, angles, accuracy) only here, at
	// the publish rate: per sample the pipeline only sums.
	const tilt::reading r = pipeline_->current_reading();
	live_.averaging = static_cast<std::uint32_t>(r.averaged);
	if (r.averaged > 0) {
		live_.pitch = r.pitch.value();
		live_.roll = r.roll.value();
		live_.accuracy = r.accuracy.value();
		live_.temperature = r.temperature.value();
		live_.yaw_rate = r.yaw_rate.value();
		live_.stationary = r.stationary;
		live_.timestamp = to_realtime_us(r.time);
	}
	if (alarm_line_) {
		const bool was = alarm_.active();
		alarm_line_->set(alarm_.update(live_.pitch, live_.roll));
		if (alarm_.active() != was)
			log_notice(alarm_.active() ? "Slope alarm on: beyond " + std::to_string(cfg_.alarm.angle) + "°"
						   : "Slope alarm off");
	}
	mark(policy_.update(live_));
	if (pending_props_ != 0) {
		// Everything of this wakeup is marked: emit now rather than in one more
		// loop iteration.
		sd_event_source_set_enabled(emit_source_.get(), SD_EVENT_OFF);
		on_emit();
	}
}

void manager::ping_watchdog(std::chrono::nanoseconds t)
{
	// Only the sample path pings: a stalled sensor stops the pings and systemd
	// restarts us. Half the interval leaves room for a late batch.
	if (watchdog_usec_ == 0)
		return;
	if (t - last_watchdog_ >= std::chrono::microseconds(watchdog_usec_ / 2)) {
		sd_notify(0, "WATCHDOG=1");
		last_watchdog_ = t;
	}
}

// --- publishing --------------------------------------------------------------

void manager::mark(std::uint32_t props)
{
	if (props == 0)
		return;
	pending_props_ |= props;
	sd_event_source_set_enabled(emit_source_.get(), SD_EVENT_ONESHOT);
}

void manager::on_emit()
{
	const std::uint32_t props = pending_props_;
	pending_props_ = 0;
	auto emit = [&](const char *iface, std::uint32_t mask) {
		auto names = property_names(props & mask);
		if (names.empty())
			return;
		names.push_back(nullptr);
		const int r = sd_bus_emit_properties_changed_strv(bus_.get(), object_path, iface,
								  const_cast<char **>(names.data()));
		if (r < 0)
			log_warning("Failed to emit PropertiesChanged: " + errno_text(r) + ", ignoring");
	};
	if (props & main_interface_props) {
		const int r = emit_main_properties_changed(*this, props);
		if (r < 0)
			log_warning("Failed to emit PropertiesChanged: " + errno_text(r) + ", ignoring");
	}
	emit(calibration_interface, calibration_interface_props);
}

void manager::set_sensor_state(const char *state)
{
	if (sensor_state_ == state)
		return;
	sensor_state_ = state;
	mark(prop_sensor_state);
}

std::string manager::calibration_state() const { return tilt::steps_to_string(active_.steps); }

double manager::sample_rate() const
{
	return backend_ && sample_source_ ? backend_->info().sample_rate_hz : 0.0;
}

std::string manager::sensor_description() const
{
	if (!backend_)
		return {};
	const auto &i = backend_->info();
	return i.model + (i.serial.empty() ? "" : " " + i.serial) + ", " + i.description;
}

void manager::notify_status()
{
	std::string status;
	if (sensor_state_ == "running")
		status = "Running: " + sensor_description() + ", " + calibration_state();
	else
		status = "No sensor (" + sensor_state_ + "), waiting";
	sd_notify(0, ("STATUS=" + status).c_str());
}

// --- pipeline and calibration ---------------------------------------------------

tilt::pipeline_config manager::pipeline_config() const
{
	tilt::pipeline_config pc;
	pc.average_n = cfg_.averaging;
	pc.mount = mount_;
	return pc;
}

void manager::build_pipeline() { pipeline_.emplace(pipeline_config(), active_); }

std::filesystem::path manager::calibration_path() const
{
	return std::filesystem::path(cfg_.state_dir) / "calibration.json";
}

void manager::load_stored_calibration()
{
	const auto path = calibration_path();
	const std::string old_state = calibration_state();
	stored_file_refused_ = false;
	std::error_code ec;
	if (!backend_ || !std::filesystem::exists(path, ec)) {
		active_ = {};
		log_info("No stored calibration at " + path.string() + ": running uncalibrated");
	} else {
		const auto &info = backend_->info();
		try {
			active_ = tilt::load_calibration(path, info.model, info.serial);
			const log_field f[] = {{"TILT_SENSOR", info.model}, {"TILT_CALIBRATION", path.string()}};
			log_message(LOG_INFO, "Loaded calibration " + calibration_state() + " from " + path.string(), f, 2);
		} catch (const tilt::error &e) {
			active_ = {};
			stored_file_refused_ = true;
			const log_field f[] = {{"TILT_SENSOR", info.model}, {"TILT_CALIBRATION", path.string()}};
			log_message(LOG_ERR, std::string("Refusing the stored calibration: ") + e.what() +
						     "; running uncalibrated, the file is kept (a Commit moves it aside)",
				    f, 2);
		}
	}
	if (calibration_state() != old_state)
		mark(prop_calibration_state);
}

void manager::save_and_apply(const tilt::calibration &cal)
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
		throw bus_error(error_store_failed, std::string("cannot store the calibration: ") + e.what());
	}
	active_ = cal;
	if (pipeline_)
		pipeline_->set_calibration(active_);
	const log_field f[] = {{"TILT_CALIBRATION", path.string()}};
	log_message(LOG_NOTICE, "Committed calibration " + calibration_state() + " to " + path.string(), f, 1);
	mark(prop_calibration_state);
	notify_status();
}

void manager::capture(sd_bus_message *message, const std::string &position, unsigned samples)
{
	start_capture(position, samples, ref_message(message));
}

void manager::start_capture(const std::string &position, unsigned samples, message_ptr reply_to)
{
	const tilt::position where = parse_capture_position(position);
	check_capture_samples(samples);
	if (!backend_ || !sample_source_ || sensor_state_ != "running")
		throw bus_error(error_no_sensor, "no sensor is running (SensorState is " + sensor_state_ + ")");
	if (capture_)
		throw bus_error(error_busy, "a capture at " + capture_->position_name() + " is running");
	const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
		std::chrono::duration<double>(cfg_.capture_timeout));
	capture_.emplace(where, samples, pipeline_->config().stationarity, timeout, progress_interval);
	capture_reply_ = std::move(reply_to);
	capture_progress_due_ = false;
	log_info("Capture at " + capture_->position_name() + " of " + std::to_string(samples) + " samples started");
	mark(prop_capturing);
}

void manager::finish_capture()
{
	if (capture_->state() == tilt::capture_state::failed) {
		// A copy: fail_capture() destroys the session that owns the text.
		fail_capture(error_not_stationary, capture_->failure());
		return;
	}
	const tilt::capture_result r = capture_->result();
	const std::string name = capture_->position_name();
	message_ptr reply = std::move(capture_reply_);
	capture_.reset();
	captures_.push_back(r);
	mark(prop_capturing | prop_captures);
	log_info("Capture at " + name + " done: " + std::to_string(r.samples) + " samples at " +
		 std::to_string(r.temperature.value()) + " °C");
	if (!reply) {
		button_zero_calibration(r);
		return;
	}
	sd_bus_message *m = nullptr;
	int ret = sd_bus_message_new_method_return(reply.get(), &m);
	message_ptr out(m);
	if (ret >= 0)
		ret = build_capture_result(out.get(), name, r, noise_of(r));
	if (ret >= 0)
		ret = sd_bus_send(nullptr, out.get(), nullptr);
	if (ret < 0)
		log_warning("Failed to reply to Capture: " + errno_text(ret) + ", ignoring");
}

void manager::fail_capture(const char *error_name, std::string message)
{
	message_ptr reply = std::move(capture_reply_);
	const std::string name = capture_ ? capture_->position_name() : "";
	capture_.reset();
	mark(prop_capturing);
	log_warning("Capture at " + name + " failed: " + message);
	if (reply)
		sd_bus_reply_method_errorf(reply.get(), error_name, "%s", message.c_str());
}

void manager::cancel_capture()
{
	if (capture_)
		fail_capture(error_cancelled, "the capture was cancelled");
}

std::string manager::compute(const std::string &method)
{
	const auto m = parse_compute_method(method);
	if (!backend_)
		throw bus_error(error_no_sensor, "no sensor: a calibration belongs to a part");
	if (captures_.empty())
		throw bus_error(error_not_enough_captures, "no captures taken yet: call Capture first");
	tilt::calibrate_options o;
	o.method = m;
	o.model = backend_->info().model;
	o.serial = backend_->info().serial;
	o.accel_axes = backend_->info().accel_axes;
	try {
		pending_ = tilt::calibrate(captures_, o);
	} catch (const tilt::calibration_error &e) {
		throw bus_error(error_not_enough_captures, e.what());
	}
	mark(prop_pending);
	return tilt::to_json_text(*pending_);
}

std::string manager::inspect() const
{
	try {
		return tilt::to_json_text(pending_ ? *pending_ : active_);
	} catch (const tilt::error &e) {
		throw bus_error(error_invalid_calibration, e.what());
	}
}

void manager::commit()
{
	if (!pending_)
		throw bus_error(error_nothing_pending, "nothing to commit: call Compute or Import first");
	save_and_apply(*pending_);
	pending_.reset();
	mark(prop_pending);
}

void manager::reset(bool factory)
{
	cancel_capture();
	captures_.clear();
	pending_.reset();
	mark(prop_captures | prop_pending);
	if (!factory)
		return;
	const auto path = calibration_path();
	std::error_code ec;
	std::filesystem::remove(path, ec);
	if (ec)
		throw bus_error(error_store_failed, "cannot delete " + path.string() + ": " + ec.message());
	stored_file_refused_ = false;
	active_ = {};
	if (pipeline_)
		pipeline_->set_calibration(active_);
	log_notice("Factory reset: stored calibration deleted, running uncalibrated");
	mark(prop_calibration_state);
	notify_status();
}

std::string manager::export_calibration() const
{
	try {
		return tilt::to_json_text(active_);
	} catch (const tilt::error &e) {
		throw bus_error(error_invalid_calibration, e.what());
	}
}

void manager::import_calibration(const std::string &text)
{
	if (!backend_)
		throw bus_error(error_no_sensor, "no sensor: an imported calibration is checked against the part");
	try {
		pending_ = tilt::from_json_text(text, {backend_->info().model, backend_->info().serial},
						"imported calibration");
	} catch (const tilt::error &e) {
		throw bus_error(error_invalid_calibration, e.what());
	}
	mark(prop_pending);
}

void manager::button_zero_calibration(const tilt::capture_result &level)
{
	// The button means "the vehicle stands level now": a zero calibration from
	// this one capture replaces the active one, as Compute("zero") + Commit.
	try {
		tilt::calibrate_options o;
		o.method = tilt::calibration_method::zero;
		o.model = backend_->info().model;
		o.serial = backend_->info().serial;
		o.accel_axes = backend_->info().accel_axes;
		save_and_apply(tilt::calibrate({level}, o));
		log_notice("Button: level zero calibration committed");
	} catch (const std::exception &e) {
		log_error(std::string("Button: zero calibration failed: ") + e.what());
	}
}

// --- GPIO, reload ------------------------------------------------------------

void manager::setup_gpio()
{
	alarm_line_.reset();
	if (cfg_.alarm.enabled()) {
		try {
			alarm_line_ = std::make_unique<gpio_output>(cfg_.alarm.chip, cfg_.alarm.line,
								    cfg_.alarm.active_low);
			log_info("Slope alarm on " + cfg_.alarm.chip + " line " + cfg_.alarm.line);
		} catch (const std::exception &e) {
			log_error("Failed to set up the alarm line " + cfg_.alarm.chip + ":" + cfg_.alarm.line +
				  ": " + e.what() + ", running without it");
		}
	}
	button_source_.reset();
	button_.reset();
	if (cfg_.button.enabled()) {
		try {
			button_ = std::make_unique<gpio_button>(cfg_.button.chip, cfg_.button.line,
								cfg_.button.active_low,
								std::chrono::milliseconds(cfg_.button.debounce_ms));
			sd_event_source *src = nullptr;
			check(sd_event_add_io(event_.get(), &src, button_->fd(), EPOLLIN,
					      manager_callbacks::button, this),
			      "Failed to watch the button");
			button_source_.reset(src);
			log_info("Level button on " + cfg_.button.chip + " line " + cfg_.button.line);
		} catch (const std::exception &e) {
			button_.reset();
			log_error("Failed to set up the button line " + cfg_.button.chip + ":" +
				  cfg_.button.line + ": " + e.what() + ", running without it");
		}
	}
}

void manager::on_button()
{
	if (!button_->read_press())
		return;
	try {
		start_capture("level", cfg_.button.samples, {});
		log_notice("Button: level capture started");
	} catch (const bus_error &e) {
		log_warning(std::string("Button: ") + e.what() + ", ignoring");
	}
}

void manager::on_steer(bool temperature)
{
	auto *dummy = dynamic_cast<tilt::dummy_backend *>(backend_.get());
	const char *sig = temperature ? "SIGUSR2" : "SIGUSR1";
	if (!dummy || !steering_) {
		log_warning(std::string(sig) + ": only the dummy backend's part can be moved, ignoring");
		return;
	}
	if (!(temperature ? steering_->has_temperatures() : steering_->has_positions())) {
		log_warning(std::string(sig) + ": " +
			    (temperature ? steering_->next_temperature(*dummy) : steering_->next_position(*dummy)) +
			    ", ignoring");
		return;
	}
	const std::string to = temperature ? steering_->next_temperature(*dummy)
					   : steering_->next_position(*dummy);
	log_notice(std::string(sig) + ": simulated part " +
		   (temperature ? "heats or cools to " : "turns to ") + to);
}

void manager::on_reload()
{
	std::vector<std::string> warnings;
	settings s;
	try {
		s = load_settings(startup_.config_path, startup_.cli, warnings);
	} catch (const std::exception &e) {
		log_error(std::string("Reload failed: ") + e.what() + ", keeping the settings");
		return;
	}
	for (const auto &w : warnings)
		log_warning(w);
	apply_settings(s);
	if (backend_ && sample_source_) {
		load_stored_calibration();
		build_pipeline();
	}
	log_info("Reloaded " + startup_.config_path + " and the calibration");
	notify_status();
}

void manager::apply_settings(const settings &s)
{
	// Only what can change without reopening the sensor; the rest needs a restart.
	const bool gpio_changed = s.alarm.chip != cfg_.alarm.chip || s.alarm.line != cfg_.alarm.line ||
				  s.alarm.active_low != cfg_.alarm.active_low ||
				  s.alarm.enabled() != cfg_.alarm.enabled() || !(s.button == cfg_.button);
	cfg_.publish_rate = s.publish_rate;
	cfg_.deadband = s.deadband;
	cfg_.averaging = s.averaging;
	cfg_.capture_timeout = s.capture_timeout;
	cfg_.alarm = s.alarm;
	cfg_.button = s.button;
	cfg_.state_dir = s.state_dir;
	policy_.set_deadbands({cfg_.deadband, 0.05, 0.05});
	alarm_.set_thresholds(cfg_.alarm.angle, cfg_.alarm.hysteresis);
	if (gpio_changed)
		setup_gpio();
}

} // namespace tiltd
