// SPDX-License-Identifier: MIT
#include "manager.hpp"

#include <cmath>
#include <csignal>
#include <ctime>
#include <system_error>

#include <systemd/sd-daemon.h>

#include "bus_errors.hpp"
#include "log.hpp"
#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"

namespace tiltd {

namespace {

// At most this many samples per wakeup: a replay or a backlog after a stall
// cannot starve the bus. At 1 kHz a wakeup normally carries 100 samples (the
// dummy) or ~50 (the IIO backend's default watermark).
constexpr std::size_t max_batch = 4096;
constexpr auto reconnect_interval = std::chrono::seconds(1);
constexpr auto replay_tick = std::chrono::milliseconds(20);
// The batch clock may fire this much late, so that the kernel can fold its
// expiry into another wakeup (µs).
constexpr std::uint64_t batch_clock_accuracy = 2000;

void check(int r, const char *what)
{
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), what);
}

// Every source gets a name: sd-event's debug output and errors say which.
sd_event_source *named(sd_event_source *s, const char *description)
{
	sd_event_source_set_description(s, description);
	return s;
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

manager &mgr(void *u) { return *static_cast<manager *>(u); }

// The C trampolines, one per source kind.
int on_samples_io(sd_event_source *, int, uint32_t, void *u)
{
	return guarded("Failed to read samples", [u] { mgr(u).on_samples_ready(); });
}
int on_samples_timer(sd_event_source *, uint64_t, void *u)
{
	return guarded("Failed to read samples", [u] { mgr(u).on_samples_ready(); });
}
int on_samples_defer(sd_event_source *, void *u)
{
	return guarded("Failed to read samples", [u] { mgr(u).on_samples_ready(); });
}
int on_emit_defer(sd_event_source *, void *u)
{
	return guarded("Failed to emit PropertiesChanged", [u] { mgr(u).on_emit(); });
}
int on_reconnect_timer(sd_event_source *, uint64_t, void *u)
{
	return guarded("Failed to reconnect", [u] { mgr(u).on_reconnect(); });
}
int on_button_io(sd_event_source *, int, uint32_t, void *u)
{
	return guarded("Failed to handle the button", [u] { mgr(u).on_button(); });
}
int on_sighup(sd_event_source *, const struct signalfd_siginfo *, void *u)
{
	return guarded("Failed to reload", [u] { mgr(u).on_reload(); });
}
int on_sigusr(sd_event_source *, const struct signalfd_siginfo *si, void *u)
{
	return guarded("Failed to move the simulated part",
		       [u, si] { mgr(u).on_steer(si->ssi_signo == SIGUSR2); });
}

std::chrono::nanoseconds clock_ns(clockid_t id)
{
	timespec ts{};
	clock_gettime(id, &ts);
	return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

void set_relative(sd_event_source *s, std::chrono::microseconds in)
{
	sd_event_source_set_time_relative(s, static_cast<std::uint64_t>(in.count()));
	sd_event_source_set_enabled(s, SD_EVENT_ONESHOT);
}

} // namespace

manager::manager(startup s, backend_factory factory)
	: startup_(std::move(s)), cfg_(startup_.initial), link_(std::move(factory)),
	  calibration_(link_, {[this](const tilt::calibration &cal) {
				       if (pipeline_) {
					       pipeline_->set_calibration(cal);
					       // Accuracy credits it only when proven this part's.
					       pipeline_->set_part_identified(calibration_.verified());
					       start_tracking();
				       }
				       measures_.set_calibration(cal);
				       notify_status();
			       },
			       [this](const std::string &position, std::size_t done, std::size_t total) {
				       bus_->emit_capture_progress(position, done, total);
			       }})
{
	sink_ = [this](const tilt::sample &smp) { on_sample(smp); };
	policy_.set_deadbands({cfg_.deadband, 0.05, 0.05});
	alarm_.set_thresholds(cfg_.alarm.angle, cfg_.alarm.hysteresis);
	calibration_.configure(calibration_config());

	sd_event *e = nullptr;
	check(sd_event_default(&e), "Failed to allocate the event loop");
	event_.reset(e);

	// SIGTERM and SIGINT end the loop (sd-event blocks and watches them);
	// SIGHUP reloads, SIGUSR1/2 steer the simulated part.
	check(sd_event_set_signal_exit(e, 1), "Failed to watch SIGTERM/SIGINT");
	sigset_t mask;
	sigemptyset(&mask);
	for (int sig : {SIGHUP, SIGUSR1, SIGUSR2})
		sigaddset(&mask, sig);
	// sd_event_add_signal() needs the signal blocked (a signalfd reads it).
	check(-pthread_sigmask(SIG_BLOCK, &mask, nullptr), "Failed to block SIGHUP/SIGUSR1/SIGUSR2");
	const struct {
		int sig;
		sd_event_signal_handler_t handler;
		const char *name;
	} signals[] = {
		{SIGHUP, on_sighup, "sighup-reload"},
		{SIGUSR1, on_sigusr, "sigusr1-turn-part"},
		{SIGUSR2, on_sigusr, "sigusr2-heat-part"},
	};
	for (const auto &sg : signals) {
		sd_event_source *src = nullptr;
		check(sd_event_add_signal(e, &src, sg.sig, sg.handler, this), "Failed to watch a signal");
		signal_sources_.emplace_back(named(src, sg.name));
	}

	bus_.emplace(startup_.bus, startup_.bus_address, e);
	measures_.attach(e, {[this] { return pipeline_ ? &*pipeline_ : nullptr; },
			     [this] { return link_.sample_rate(); }});
	measures_.set_motion_limit(cfg_.capture_timeout);

	sd_event_source *src = nullptr;
	check(sd_event_add_defer(e, &src, on_emit_defer, this), "Failed to add the emitter");
	emit_source_.reset(named(src, "emit-properties-changed"));
	sd_event_source_set_enabled(src, SD_EVENT_OFF);
	check(sd_event_add_time(e, &src, CLOCK_MONOTONIC, 0, 1000, on_reconnect_timer, this),
	      "Failed to add the reconnect timer");
	reconnect_source_.reset(named(src, "sensor-reconnect-liveness"));
	sd_event_source_set_enabled(src, SD_EVENT_OFF);

	if (sd_watchdog_enabled(0, &watchdog_usec_) <= 0)
		watchdog_usec_ = 0;

	bus_->add_objects(*this);
	setup_gpio();
	announced_ = state_values();
	open_sensor();
	bus_->request_name();
}

manager::~manager()
{
	sample_source_.reset();
	// The period in progress ends and is saved.
	if (pipeline_)
		tracking_.stop(*pipeline_);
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
		log_error("Event loop failed: " + tilt::errno_text(r));
		return 1;
	}
	return 0;
}

calibration_settings manager::calibration_config() const
{
	calibration_settings c;
	c.state_dir = cfg_.state_dir;
	c.capture_timeout = cfg_.capture_timeout;
	return c;
}

// --- the sensor ---------------------------------------------------------------

void manager::open_sensor()
{
	steering_.reset();
	if (!link_.open(cfg_)) {
		sensor_stopped();
		return;
	}
	if (cfg_.backend == backend_kind::dummy)
		steering_.emplace(parse_dummy_steps(cfg_.dummy_scenario));
	attach_sensor();
}

void manager::attach_sensor()
{
	calibration_.load();
	build_pipeline();
	policy_.reset();
	live_ = {};
	dropped_.restart(link_.sample_rate());

	sd_event_source *src = nullptr;
	switch (link_.wakeup()) {
	case pacing::poll_fd:
		check(sd_event_add_io(event_.get(), &src, link_.poll_fd(), EPOLLIN, on_samples_io, this),
		      "Failed to watch the sensor");
		named(src, "sensor-samples");
		break;
	case pacing::batch_clock:
		// Polled, the IIO buffer would wake us for every sample it takes in,
		// whatever its watermark: a clock reads it a batch at a time.
		check(sd_event_add_time_relative(event_.get(), &src, CLOCK_MONOTONIC,
						 static_cast<std::uint64_t>(link_.batch_interval().count()),
						 batch_clock_accuracy, on_samples_timer, this),
		      "Failed to add the sensor's batch clock");
		named(src, "sensor-batch-clock");
		break;
	case pacing::timer:
		// A file has no clock: a timer releases the samples the file's rate
		// owes since the last tick.
		check(sd_event_add_time_relative(event_.get(), &src, CLOCK_MONOTONIC, 0, 1000,
						 on_samples_timer, this),
		      "Failed to add the replay timer");
		named(src, "replay-pacing");
		sd_event_source_set_enabled(src, SD_EVENT_ONESHOT);
		(void)link_.owed(now(), max_batch);
		break;
	case pacing::always_ready:
		// Unpaced: as fast as allowed, one batch per loop iteration, below the
		// bus and signals so they are still served.
		check(sd_event_add_defer(event_.get(), &src, on_samples_defer, this),
		      "Failed to add the replay source");
		named(src, "replay-unpaced");
		sd_event_source_set_priority(src, SD_EVENT_PRIORITY_IDLE);
		sd_event_source_set_enabled(src, SD_EVENT_ON);
		break;
	}
	sample_source_.reset(src);
	// While running, the reconnect timer becomes the liveness check.
	(void)link_.stalled();
	arm_reconnect();
	changed();
}

void manager::sensor_stopped()
{
	sample_source_.reset();
	calibration_.sensor_lost();
	measures_.sensor_lost();
	live_ = {};
	// Published as changed, to "not available": a client that follows the
	// signals must not keep the last reading.
	mark(policy_.update(live_));
	if (alarm_line_)
		alarm_line_->set(false);
	if (cfg_.backend != backend_kind::replay)
		arm_reconnect();
	changed();
	notify_status();
}

void manager::sensor_stalled()
{
	dropped_.stalled(); // the samples the sensor never made are not dropped ones
	live_ = {};
	mark(policy_.update(live_));
	if (alarm_line_)
		alarm_line_->set(false);
	changed();
	notify_status();
}

void manager::arm_reconnect() { set_relative(reconnect_source_.get(), reconnect_interval); }

void manager::on_reconnect()
{
	if (link_.running()) {
		// An unbound IIO device never wakes its buffer's poll fd (the core
		// reports no events once the device is gone), so a second without
		// samples makes us read on our own: the read reports the loss. A
		// sensor that is only stalled reads nothing and starves the watchdog.
		// Nothing even then: the stall shows (SensorState fault, no reading)
		// until samples come again.
		if (link_.stalled()) {
			on_samples_ready();
			if (link_.running() && link_.stalled() && link_.mark_stalled())
				sensor_stalled();
		}
		if (link_.running())
			arm_reconnect();
		return;
	}
	// Waiting for a sensor is a state, not a hang: the loop is alive, so the
	// watchdog is fed here too. Only a running sensor that stops delivering
	// starves it.
	ping_watchdog(now());
	if (!link_.backend()) {
		open_sensor();
	} else if (link_.reconnect(cfg_)) {
		attach_sensor();
	} else {
		sensor_stopped();
		return;
	}
	notify_status();
}

void manager::on_samples_ready()
{
	if (!link_.running())
		return;
	std::size_t want = max_batch;
	if (link_.wakeup() == pacing::timer) {
		want = link_.owed(now(), max_batch);
		set_relative(sample_source_.get(), replay_tick);
	} else if (link_.wakeup() == pacing::batch_clock) {
		// From now, not from the last expiry: a late read that took a
		// backlog leaves the next a whole batch to gather.
		set_relative(sample_source_.get(), link_.batch_interval());
	}
	const read_result r = link_.read(sink_, want);
	// Told before the batch pings the watchdog again.
	if (r.resumed)
		notify_status();
	after_batch(r.samples);
	if (r.stopped)
		sensor_stopped();
}

void manager::on_sample(const tilt::sample &s)
{
	dropped_.push(s.time);
	pipeline_->push(s);
	tracking_.on_sample(s, *pipeline_);
	calibration_.push(s, now());
	measures_.push(s);
}

void manager::after_batch(std::size_t n)
{
	calibration_.after_batch();
	measures_.after_batch();
	if (n == 0) {
		changed();
		return;
	}
	const auto t = now();
	ping_watchdog(t);
	if (t >= next_publish_) {
		// Publishing rides on the sample wakeups (no timer of its own) on a
		// grid of 1/publish_rate: never two in one period, and no drift from
		// late batches.
		const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(
			std::chrono::duration<double>(1.0 / cfg_.publish_rate));
		next_publish_ = t - next_publish_ < period ? next_publish_ + period : t + period;
		publish_reading();
	}
	changed();
	if (pending_props_ != 0) {
		// Everything of this wakeup is marked: emit now rather than in one
		// more loop iteration.
		sd_event_source_set_enabled(emit_source_.get(), SD_EVENT_OFF);
		on_emit();
	}
}

void manager::publish_reading()
{
	// The mean becomes a reading (calibration, angles, accuracy) only here, at
	// the publish rate: per sample the pipeline only sums.
	const tilt::reading r = pipeline_->current_reading();
	live_[property::averaging] = static_cast<std::uint32_t>(r.averaged);
	if (!r.valid) {
		// No mean, or one that gave no finite angle: nothing is shown as a
		// measurement (the readings are "not available", NaN).
		const property_values none;
		for (const auto &p : tilt1::properties)
			if (p.rule != tilt1::publish_rule::state && p.id != property::averaging)
				live_[p.id] = none[p.id];
	} else {
		live_[property::pitch] = r.pitch.value();
		live_[property::roll] = r.roll.value();
		live_[property::accuracy] = r.accuracy.value();
		live_[property::temperature] = r.temperature.value();
		live_[property::yaw_rate] = r.yaw_rate.value();
		live_[property::stationary] = r.stationary;
		live_[property::timestamp] = link_.to_realtime_us(r.time);
	}
	live_[property::samples_dropped] = dropped_.count();
	if (alarm_line_) {
		const bool was = alarm_.active();
		alarm_line_->set(alarm_.update(std::get<double>(live_[property::pitch]),
					       std::get<double>(live_[property::roll])));
		if (alarm_.active() != was)
			log_notice(alarm_.active() ? "Slope alarm on: beyond " + std::to_string(cfg_.alarm.angle) + "°"
						   : "Slope alarm off");
	}
	mark(policy_.update(live_));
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

// --- properties and publishing ---------------------------------------------------

property_values manager::state_values() const
{
	property_values v;
	v[property::calibration_state] = calibration_.calibration_state();
	v[property::sample_rate] = link_.sample_rate();
	v[property::sensor_state] = std::string(to_string(link_.state()));
	v[property::sensor] = link_.description();
	std::vector<capture_row> rows;
	for (const auto &c : calibration_.captures())
		rows.push_back({tilt::to_string(c.where), static_cast<std::uint32_t>(c.samples),
				c.temperature.value(), noise_of(c)});
	v[property::captures] = std::move(rows);
	v[property::capturing] = calibration_.capturing();
	v[property::pending] = calibration_.pending();
	const double t = std::get<double>(live_[property::temperature]);
	const offset_tracking_status ts = tracking_.status(tilt::celsius{std::isfinite(t) ? t : 25.0});
	v[property::offset_tracking] = ts.state;
	v[property::offset_correction] = std::vector<double>(ts.correction_mg.begin(), ts.correction_mg.end());
	v[property::offset_uncertainty] =
		std::vector<double>(ts.uncertainty_mg.begin(), ts.uncertainty_mg.end());
	v[property::offset_periods] = ts.periods_used;
	v[property::offset_periods_seen] = ts.periods_seen;
	return v;
}

property_value manager::property(tilt1::property p) const
{
	if (tilt1::info(p).rule != tilt1::publish_rule::state)
		return policy_.published()[p];
	return state_values()[p];
}

property_values manager::snapshot() const
{
	property_values v = state_values();
	for (const auto &p : tilt1::properties)
		if (p.rule != tilt1::publish_rule::state)
			v[p.id] = live_[p.id];
	return v;
}

void manager::changed()
{
	const property_values now = state_values();
	std::uint32_t props = 0;
	for (const auto &p : tilt1::properties)
		if (p.rule == tilt1::publish_rule::state && now[p.id] != announced_[p.id]) {
			announced_[p.id] = now[p.id];
			props |= tilt1::bit(p.id);
		}
	if (props & tilt1::bit(property::calibration_state))
		notify_status();
	mark(props);
}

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
	property_values values = announced_;
	for (const auto &p : tilt1::properties)
		if (p.rule != tilt1::publish_rule::state)
			values[p.id] = policy_.published()[p.id];
	bus_->emit_properties_changed(values, props);
}

void manager::notify_status()
{
	std::string status;
	if (link_.delivering())
		status = "Running: " + link_.description() + ", " + calibration_.calibration_state();
	else if (link_.running())
		status = "Stalled: no samples from " + link_.description() + ", waiting";
	else
		status = std::string("No sensor (") + to_string(link_.state()) + "), waiting";
	sd_notify(0, ("STATUS=" + status).c_str());
}

void manager::build_pipeline()
{
	tilt::pipeline_config pc;
	pc.average_n = cfg_.averaging;
	pc.mount = link_.mount();
	// A source without a temperature channel: Accuracy takes the full drift.
	if (const tilt::backend *b = link_.backend())
		pc.temperature_measured = b->info().has_temperature;
	pc.part_identified = calibration_.verified();
	pipeline_.emplace(pc, calibration_.active());
	start_tracking();
}

// The tracker follows the calibration in use on this part: loaded again, or
// started afresh when its state was made under another calibration.
void manager::start_tracking()
{
	const tilt::backend *b = link_.backend();
	if (!pipeline_ || !b)
		return;
	tracking_.start(cfg_.offset_tracking, cfg_.state_dir, b->info().model, b->info().serial,
			calibration_.active(), *pipeline_);
}

void manager::reset_offset_tracking()
{
	if (!pipeline_ || !tracking_.active())
		throw bus_error(tilt1::error::invalid_argument,
				"no offset tracking to reset: " + tracking_.status(tilt::celsius{25.0}).state);
	try {
		tracking_.reset(*pipeline_);
	} catch (const tilt::error &e) {
		throw bus_error(tilt1::error::store_failed,
				std::string("offset tracking not reset: ") + e.what());
	}
}

// --- GPIO, steering, reload ------------------------------------------------------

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
			check(sd_event_add_io(event_.get(), &src, button_->fd(), EPOLLIN, on_button_io, this),
			      "Failed to watch the button");
			button_source_.reset(named(src, "level-button"));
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
		calibration_.capture("level", cfg_.button.samples, {});
		log_notice("Button: level capture started");
	} catch (const bus_error &e) {
		log_warning(std::string("Button: ") + e.what() + ", ignoring");
	}
	changed();
}

void manager::on_steer(bool temperature)
{
	auto *dummy = dynamic_cast<tilt::dummy_backend *>(link_.backend());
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
	if (link_.running()) {
		calibration_.load();
		build_pipeline();
	}
	log_info("Reloaded " + startup_.config_path + " and the calibration");
	changed();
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
	cfg_.offset_tracking = s.offset_tracking;
	cfg_.alarm = s.alarm;
	cfg_.button = s.button;
	cfg_.state_dir = s.state_dir;
	policy_.set_deadbands({cfg_.deadband, 0.05, 0.05});
	alarm_.set_thresholds(cfg_.alarm.angle, cfg_.alarm.hysteresis);
	calibration_.configure(calibration_config());
	measures_.set_motion_limit(cfg_.capture_timeout);
	if (gpio_changed)
		setup_gpio();
}

} // namespace tiltd
