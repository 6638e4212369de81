// SPDX-License-Identifier: MIT
#include "measure.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <ctime>
#include <system_error>

#include "bus_errors.hpp"
#include "log.hpp"
#include "tilt/errno_text.hpp"
#include "tilt1_api.hpp"

namespace tiltd {

namespace {

constexpr auto progress_interval = std::chrono::milliseconds(250);

void check(int r, const char *what)
{
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), what);
}

std::string sender_of(sd_bus_message *m)
{
	const char *s = sd_bus_message_get_sender(m);
	return s ? s : "?";
}

} // namespace

measure_service::~measure_service()
{
	answer_all(error::cancelled, "tiltd is stopping");
}

void measure_service::attach(sd_event *event, measure_source source)
{
	event_ = event;
	source_ = std::move(source);
	sd_event_source *s = nullptr;
	check(sd_event_add_time(event_, &s, CLOCK_MONOTONIC, 0, 1000, on_timer, this),
	      "Failed to add the Measure deadline timer");
	timer_.reset(s);
	sd_event_source_set_description(s, "measure-deadline");
	sd_event_source_set_enabled(s, SD_EVENT_OFF);
}

std::chrono::nanoseconds measure_service::now() const
{
	std::uint64_t usec = 0;
	if (event_ && sd_event_now(event_, CLOCK_MONOTONIC, &usec) >= 0)
		return std::chrono::microseconds(usec);
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

void measure_service::start(sd_bus_message *call, double accuracy_deg, std::uint32_t timeout_s)
{
	const measure_request req = parse_measure_request(accuracy_deg, timeout_s, motion_limit_s_);
	const tilt::pipeline *p = source_.pipeline ? source_.pipeline() : nullptr;
	if (!p)
		throw bus_error(error::no_sensor, "no sensor is running: nothing to measure");
	if (callers_.size() >= max_callers)
		throw bus_error(error::busy, std::to_string(max_callers) +
						     " measurements are waiting already; try again when one ends");

	const auto t = now();
	auto c = std::make_unique<caller>(caller{
		this, measure_session(p->config(), p->current_calibration(),
				      source_.sample_rate ? source_.sample_rate() : 0.0, req, t),
		ref_message(call), nullptr, t});
	// The same reading as tiltd's: its in-service offset correction too.
	c->session.set_offset_correction(p->offset_correction());
	// A caller that leaves the bus (or is killed) is forgotten: no one is left
	// to answer, and its mean would run until the deadline for nothing.
	sd_bus_track *track = nullptr;
	check(sd_bus_track_new(sd_bus_message_get_bus(call), &track, on_caller_gone, c.get()),
	      "Failed to track the caller");
	c->track.reset(track);
	check(sd_bus_track_add_sender(track, call), "Failed to track the caller");
	log_info("Measure for " + sender_of(call) + ": ±" + std::to_string(req.accuracy_deg) +
		 "° within " + std::to_string(timeout_s) + " s, up to " +
		 std::to_string(c->session.window()) + " samples");
	callers_.push_back(std::move(c));
	arm_timer();
}

void measure_service::after_batch()
{
	if (!callers_.empty())
		judge(now());
}

void measure_service::judge(std::chrono::nanoseconds t)
{
	// Answered callers go after the loop: answering never changes callers_.
	for (auto &c : callers_) {
		if (c->session.update(t) == measure_state::running)
			progress(*c, t);
		else
			answer(*c);
	}
	std::erase_if(callers_, [](const auto &c) { return c->session.state() != measure_state::running; });
	arm_timer();
}

void measure_service::answer(caller &c)
{
	const measure_session &s = c.session;
	const std::string who = sender_of(c.call.get());
	int r = 0;
	if (s.state() == measure_state::reached) {
		const tilt::reading &rd = s.reading();
		r = sd_bus_reply_method_return(c.call.get(), "ddddu", rd.pitch.value(), rd.roll.value(),
					       rd.accuracy.value(), rd.temperature.value(),
					       static_cast<std::uint32_t>(rd.averaged));
		log_info("Measure for " + who + ": ±" + std::to_string(rd.accuracy.value()) + "° from " +
			 std::to_string(rd.averaged) + " samples");
	} else {
		r = sd_bus_reply_method_errorf(c.call.get(), s.failure_error(), "%s", s.failure().c_str());
		log_info("Measure for " + who + " failed: " + s.failure());
	}
	if (r < 0)
		log_warning("Failed to answer Measure: " + tilt::errno_text(r) + ", ignoring");
}

void measure_service::progress(caller &c, std::chrono::nanoseconds t)
{
	if (t - c.last_progress < progress_interval)
		return;
	c.last_progress = t;
	// Addressed to the caller: another caller's progress is none of its business.
	sd_bus_message *raw = nullptr;
	int r = sd_bus_message_new_signal(sd_bus_message_get_bus(c.call.get()), &raw, tilt1::object_path,
					  tilt1::main_interface, "MeasureProgress");
	message_ptr m(raw);
	if (r >= 0)
		r = sd_bus_message_set_destination(raw, sd_bus_message_get_sender(c.call.get()));
	const tilt::reading &rd = c.session.reading();
	const double accuracy = rd.valid ? rd.accuracy.value() : std::nan("");
	if (r >= 0)
		r = sd_bus_message_append(raw, "ddub", accuracy, c.session.request().accuracy_deg,
					  static_cast<std::uint32_t>(rd.averaged), rd.stationary ? 1 : 0);
	if (r >= 0)
		r = sd_bus_send(nullptr, raw, nullptr);
	if (r < 0)
		log_warning("Failed to emit MeasureProgress: " + tilt::errno_text(r) + ", ignoring");
}

void measure_service::answer_all(const char *error_name, const std::string &message)
{
	for (auto &c : callers_) {
		const int r = sd_bus_reply_method_errorf(c->call.get(), error_name, "%s", message.c_str());
		if (r < 0)
			log_warning("Failed to answer Measure: " + tilt::errno_text(r) + ", ignoring");
	}
	if (!callers_.empty())
		log_info("Measure: " + std::to_string(callers_.size()) + " caller(s) answered: " + message);
	callers_.clear();
	arm_timer();
}

void measure_service::sensor_lost()
{
	answer_all(error::no_sensor, "the sensor went away during the measurement");
}

void measure_service::set_calibration(const tilt::calibration &cal)
{
	for (auto &c : callers_)
		c->session.set_calibration(cal);
}

void measure_service::forget(const caller *gone)
{
	std::erase_if(callers_, [gone](const auto &c) { return c.get() == gone; });
	arm_timer();
}

void measure_service::arm_timer()
{
	if (!timer_)
		return;
	if (callers_.empty()) {
		sd_event_source_set_enabled(timer_.get(), SD_EVENT_OFF);
		return;
	}
	const auto next = std::min_element(callers_.begin(), callers_.end(), [](const auto &a, const auto &b) {
				  return a->session.deadline() < b->session.deadline();
			  })->get()->session.deadline();
	const auto usec = std::chrono::duration_cast<std::chrono::microseconds>(next).count();
	sd_event_source_set_time(timer_.get(), static_cast<std::uint64_t>(std::max<long long>(usec, 0)));
	sd_event_source_set_enabled(timer_.get(), SD_EVENT_ONESHOT);
}

int measure_service::on_timer(sd_event_source *, uint64_t, void *userdata)
{
	auto *self = static_cast<measure_service *>(userdata);
	try {
		// A deadline with no sample since (a stalled sensor): judged all the same.
		self->judge(self->now());
	} catch (const std::exception &e) {
		log_error(std::string("Measure deadline: ") + e.what());
	} catch (...) {
		log_error("Measure deadline: unknown error");
	}
	return 0;
}

int measure_service::on_caller_gone(sd_bus_track *, void *userdata)
{
	auto *c = static_cast<caller *>(userdata);
	try {
		log_info("Measure for " + sender_of(c->call.get()) + ": the caller left, dropped");
		c->service->forget(c);
	} catch (...) {
		log_error("Measure: failed to drop a caller that left");
	}
	return 0;
}

} // namespace tiltd
