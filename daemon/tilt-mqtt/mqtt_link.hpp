// SPDX-License-Identifier: MIT
// The connection to the broker: a libmosquitto client driven by tiltd's kind of
// event loop (sd-event), connecting, keeping alive, reconnecting with backoff
// and stopping cleanly.
//
// Why in sd-event and not mosquitto_loop_start()'s thread: one thread, so the bus
// callbacks and the MQTT callbacks never run at once and share state without
// locks; and libmosquitto's own loop ends, silently, on a TLS error (its thread
// just returns), where the bridge must log it and try again. The socket is
// watched by an sd-event io source (EPOLLOUT only while libmosquitto has
// something to write) and a one-second timer runs its keepalive. On readiness
// the bridge calls mosquitto_loop() with a zero timeout rather than
// mosquitto_loop_read()/write(): in libmosquitto 2.0 only mosquitto_loop()
// carries a TLS handshake that did not finish at once, and with a zero timeout
// it does not block. The backoff between attempts is tilt-mqtt's own
// (backoff.hpp): mosquitto_reconnect_delay_set() acts only inside
// libmosquitto's loops.
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include "backoff.hpp"
#include "mosquitto_handles.hpp"
#include "sd_handles.hpp"

namespace tilt_mqtt {

struct mqtt_options {
	std::string host;
	int port = 1883;
	std::string client_id;
	int keepalive = 30;
	std::string username; // empty: no authentication
	std::string password;
	std::string password_origin; // where the password came from, for messages
	std::string cafile;   // empty: no TLS
	std::string certfile;
	std::string keyfile;
	int qos = 1;
	std::string will_topic; // the will: "offline", retained, on this topic
	std::chrono::seconds reconnect_delay{1};
	std::chrono::seconds reconnect_delay_max{60};
};

// Exit codes of a fatal connection problem.
inline constexpr int exit_config = 2;        // a setting the broker cannot accept
inline constexpr int exit_not_permitted = 4; // the broker refused the credentials

class mqtt_link {
public:
	struct callbacks {
		std::function<void()> connected;                      // the broker accepted us
		std::function<void(int exit_code, const std::string &why)> fatal; // retrying cannot help
	};

	// Sets the client up (credentials, TLS, will); throws config_error when
	// libmosquitto refuses a setting (an unreadable CA file, a bad key).
	mqtt_link(sd_event *e, mqtt_options o, callbacks cb);
	~mqtt_link();
	mqtt_link(const mqtt_link &) = delete;
	mqtt_link &operator=(const mqtt_link &) = delete;

	// The first connection attempt (later ones follow by themselves).
	void start();
	[[nodiscard]] bool connected() const { return state_ == state::connected; }
	[[nodiscard]] std::string where() const;

	// Queues a message with the configured QoS; false when not connected or
	// libmosquitto refused it (logged).
	bool publish(const std::string &topic, const std::string &payload, bool retain);

	// Publishes `payload` on `topic` (retained) when connected, disconnects
	// cleanly (so the broker does not send the will) and calls done() once the
	// socket is closed, or after 3 s at the latest.
	void stop(const std::string &topic, const std::string &payload, std::function<void()> done);

private:
	enum class state { idle, connecting, connected, waiting, stopping, stopped };

	static void on_connect(mosquitto *, void *self, int rc) noexcept;
	static void on_disconnect(mosquitto *, void *self, int rc) noexcept;
	static void on_log(mosquitto *, void *self, int level, const char *text) noexcept;
	static int on_io(sd_event_source *, int, uint32_t, void *self) noexcept;
	static int on_tick(sd_event_source *, uint64_t, void *self) noexcept;
	static int on_retry(sd_event_source *, uint64_t, void *self) noexcept;
	static int on_stop_timeout(sd_event_source *, uint64_t, void *self) noexcept;

	void attempt();
	void step();
	// After every call into libmosquitto: act on what its callbacks recorded,
	// follow its socket, or schedule the next attempt.
	void settle(int rc, int err);
	void lost(int rc, int err);
	void watch(int fd);
	void finish_stop();
	[[nodiscard]] std::string why(int rc, int err) const;

	sd_event *event_;
	mqtt_options opt_;
	callbacks cb_;
	mosquitto_ptr m_;
	backoff backoff_;
	state state_ = state::idle;
	bool first_attempt_ = true;
	tiltd::source_ptr io_;
	int io_fd_ = -1;
	tiltd::source_ptr tick_;
	tiltd::source_ptr retry_;
	tiltd::source_ptr stop_timer_;
	std::function<void()> stop_done_;
	// Recorded by the callbacks (they run inside libmosquitto's calls).
	bool just_connected_ = false;
	int refused_ = 0;          // a CONNACK's refusal code
	std::string last_error_;   // libmosquitto's last error line (OpenSSL's text)
};

} // namespace tilt_mqtt
