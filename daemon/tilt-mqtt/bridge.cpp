// SPDX-License-Identifier: MIT
#include "bridge.hpp"

#include <chrono>
#include <exception>
#include <sstream>

#include <systemd/sd-daemon.h>
#include <time.h>

#include "log.hpp"
#include "payload.hpp"
#include "tilt/errno_text.hpp"

namespace tilt_mqtt {

using tiltd::property;

namespace {

std::chrono::nanoseconds monotonic_now()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

} // namespace

bridge::bridge(sd_event *e, const settings &s, mqtt_options mqtt, const bus_options &bus)
	: event_(e), publish_(s.publish), reading_topic_(reading_topic(s.publish)),
	  status_topic_(status_topic(s.publish)),
	  tiltd_(e, bus.address, bus.user_bus,
		 {[this] { on_tiltd(); }, [this](const std::string &why) { fatal(1, why); }}),
	  mqtt_(e, std::move(mqtt),
		{[this] { on_connected(); }, [this](int code, const std::string &why) { fatal(code, why); }}),
	  policy_({s.publish.deadband, s.publish.temperature_deadband, s.publish.yaw_rate_deadband}),
	  limit_(s.publish.rate)
{
}

void bridge::start()
{
	std::ostringstream o;
	o << publish_.rate;
	const std::string rate_text = o.str();
	log_info("Publishing tiltd's readings to " + mqtt_.where() + " on " + reading_topic_ + " (QoS " +
		 std::to_string(publish_.qos) + (publish_.retain ? ", retained" : "") + ", at most " +
		 rate_text + "/s), status on " + status_topic_);
	mqtt_.start();
}

void bridge::stop()
{
	if (stopping_)
		return;
	stopping_ = true;
	slot_timer_.reset();
	log_info("Stopping: offline on " + status_topic_);
	mqtt_.stop(status_topic_, "offline", [this] { sd_event_exit(event_, 0); });
}

void bridge::fatal(int code, const std::string &why)
{
	log_error(why);
	sd_notify(0, ("STATUS=Failed: " + why).c_str());
	stopping_ = true;
	slot_timer_.reset();
	sd_event_exit(event_, code);
}

void bridge::on_connected()
{
	if (stopping_)
		return;
	mqtt_.publish(status_topic_, "online", true);
	// What the broker had retained may be gone: the current reading again.
	policy_.reset();
	published_state_.reset();
	consider(true);
	notify_status();
}

void bridge::on_tiltd()
{
	if (!stopping_)
		consider(false);
}

std::string bridge::state_key() const
{
	if (!tiltd_.present())
		return "absent";
	const auto &v = tiltd_.values();
	return std::get<std::string>(v[property::sensor_state]) + '\n' +
	       std::get<std::string>(v[property::calibration_state]) + '\n' +
	       std::get<std::string>(v[property::sensor]);
}

void bridge::consider(bool force)
{
	if (stopping_ || !mqtt_.connected() || !tiltd_.known())
		return;
	tiltd::publish_policy trial = policy_;
	const std::uint32_t moved = tiltd_.present() ? trial.update(tiltd_.values()) : 0;
	const std::string key = state_key();
	const bool state_changed = published_state_ != key;
	if (!force && moved == 0 && !state_changed)
		return;
	const auto now = monotonic_now();
	if (!force && !limit_.take(now)) {
		if (!slot_timer_) {
			sd_event_source *s = nullptr;
			const auto at = std::chrono::duration_cast<std::chrono::microseconds>(limit_.next_slot());
			const int r = sd_event_add_time(event_, &s, CLOCK_MONOTONIC,
							static_cast<std::uint64_t>(at.count()), 1000, on_slot, this);
			if (r < 0) {
				log_error("Cannot add the rate limit's timer: " + tilt::errno_text(-r));
				return;
			}
			sd_event_source_set_description(s, "mqtt-rate-slot");
			slot_timer_.reset(s);
		}
		return;
	}
	if (force)
		(void)limit_.take(now);
	const std::string payload = reading_payload(tiltd_.values(), tiltd_.present());
	if (mqtt_.publish(reading_topic_, payload, publish_.retain)) {
		policy_ = trial;
		if (published_state_ != key) {
			published_state_ = key;
			notify_status();
		}
	}
}

void bridge::notify_status()
{
	std::string tiltd = !tiltd_.known()	? "asking"
			    : tiltd_.present() ? std::get<std::string>(tiltd_.values()[property::sensor_state])
					       : std::string(tiltd_unavailable);
	sd_notify(0, ("STATUS=" + std::string(mqtt_.connected() ? "Connected to " : "Connecting to ") +
		      mqtt_.where() + "; tiltd: " + tiltd)
			     .c_str());
}

int bridge::on_slot(sd_event_source *, uint64_t, void *self) noexcept
{
	auto *b = static_cast<bridge *>(self);
	try {
		b->slot_timer_.reset();
		b->consider(false);
	} catch (const std::exception &e) {
		log_error(std::string("publishing: ") + e.what());
	} catch (...) {
	}
	return 0;
}

} // namespace tilt_mqtt
