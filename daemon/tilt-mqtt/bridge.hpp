// SPDX-License-Identifier: MIT
// The bridge: tiltd's readings (tiltd_subscription) to the broker (mqtt_link).
// A reading goes out on <prefix>/reading when the angles, Accuracy, temperature or
// yaw rate moved beyond their deadbands (tiltd's publish_policy, with the
// bridge's own bands) or the state
// changed (SensorState, CalibrationState, Sensor, tiltd on or off the bus), at
// most `rate` times a second: a change inside a period waits for the next slot,
// so the last value is never lost. On every (re)connection "online" goes to
// <prefix>/status and the current reading after it, both retained, since a
// broker that restarted without persistence has forgotten them.
#pragma once

#include <optional>
#include <string>

#include "config.hpp"
#include "mqtt_link.hpp"
#include "publish_policy.hpp"
#include "rate_limit.hpp"
#include "sd_handles.hpp"
#include "tiltd_subscription.hpp"

namespace tilt_mqtt {

struct bus_options {
	std::string address; // empty: the system bus
	bool user_bus = false;
};

class bridge {
public:
	// Throws config_error (a setting libmosquitto refuses) or std::runtime_error
	// (no bus).
	bridge(sd_event *e, const settings &s, mqtt_options mqtt, const bus_options &bus);

	void start();
	// SIGTERM: "offline" on the status topic, a clean DISCONNECT, then the loop
	// exits with 0.
	void stop();

private:
	static int on_slot(sd_event_source *, uint64_t, void *self) noexcept;

	void on_connected();
	void on_tiltd();
	void fatal(int code, const std::string &why);
	// Publishes the current reading if it is due: moved or changed, and a slot
	// of the rate limit free (else the slot timer is armed). `force`: also when
	// nothing moved (a new connection).
	void consider(bool force);
	[[nodiscard]] std::string state_key() const;
	void notify_status();

	sd_event *event_;
	publish_settings publish_;
	std::string reading_topic_, status_topic_;
	tiltd_subscription tiltd_;
	mqtt_link mqtt_;
	tiltd::publish_policy policy_;
	rate_limit limit_;
	tiltd::source_ptr slot_timer_;
	std::optional<std::string> published_state_;
	bool stopping_ = false;
};

} // namespace tilt_mqtt
