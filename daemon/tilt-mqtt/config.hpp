// SPDX-License-Identifier: MIT
// tilt-mqtt's settings: defaults in one place, /etc/tilt-mqtt/tilt-mqtt.conf (INI,
// inih's dialect as tiltd.conf) over them. Unlike tiltd, every problem of the file
// is an error that stops the start (exit 2): a bridge that fell back to a default
// could send the readings, and the password, unencrypted or to another broker.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace tilt_mqtt {

struct broker_settings {
	std::string host = "localhost";
	unsigned port = 1883;
	std::string client_id;          // empty: "tilt-mqtt-" + host name
	unsigned keepalive = 30;        // s; also bounds a connect that gets no answer
	std::string username;           // empty: no authentication
	std::string password_file;      // a credential name (no '/') or a path
	unsigned reconnect_delay = 1;   // s, the first retry after a failure
	unsigned reconnect_delay_max = 60; // s, the longest wait between retries
	friend bool operator==(const broker_settings &, const broker_settings &) = default;
};

struct tls_settings {
	std::string cafile;   // set: TLS on, the broker verified against this CA
	std::string certfile; // client certificate (optional, with keyfile)
	std::string keyfile;  // its key: a credential name (no '/') or a path
	[[nodiscard]] bool enabled() const { return !cafile.empty(); }
	friend bool operator==(const tls_settings &, const tls_settings &) = default;
};

struct publish_settings {
	std::string prefix;      // topics <prefix>/reading, <prefix>/status; empty: "tilt/" + host name
	int qos = 1;
	bool retain = true;      // the last reading stays on the broker for late subscribers
	double rate = 1.0;       // Hz, at most this many readings per second
	double deadband = 0.05;  // °, Pitch/Roll/Accuracy republished beyond this
	// Wider than tiltd's 0.05 on the bus: the gyro's noise alone moves the yaw
	// rate by tenths of a °/s, and each message costs on a metered link.
	double temperature_deadband = 0.5; // °C
	double yaw_rate_deadband = 1.0;    // °/s
	friend bool operator==(const publish_settings &, const publish_settings &) = default;
};

struct settings {
	broker_settings broker;
	tls_settings tls;
	publish_settings publish;
	friend bool operator==(const settings &, const settings &) = default;
};

// Anything in the file that cannot be used; the message names the key and why.
class config_error : public std::runtime_error {
public:
	using std::runtime_error::runtime_error;
};

inline constexpr const char *default_config_path = "/etc/tilt-mqtt/tilt-mqtt.conf";
inline constexpr std::uintmax_t max_config_bytes = 64 * 1024;

// The topics under a prefix.
[[nodiscard]] std::string reading_topic(const publish_settings &p);
[[nodiscard]] std::string status_topic(const publish_settings &p);

// Why `prefix` cannot start a topic name, or "" when it can: MQTT topic names are
// non-empty UTF-8 without NUL or the wildcards + and #; a prefix also neither
// starts nor ends with '/' (the topics are <prefix>/reading and <prefix>/status).
[[nodiscard]] std::string topic_prefix_problem(const std::string &prefix);

// Settings from INI text; `hostname` fills the defaults that name the machine.
// Throws config_error on the first problem ("config: [section] key=value: why").
[[nodiscard]] settings parse_settings(const std::string &ini_text, const std::string &hostname);

// Reads the file: a missing default_config_path means every default; any other
// missing file, a non-regular file or one over max_config_bytes is a config_error.
[[nodiscard]] settings load_settings(const std::string &path, const std::string &hostname);

} // namespace tilt_mqtt
