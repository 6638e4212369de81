// SPDX-License-Identifier: MIT
// tiltd's settings: defaults in one place, /etc/tiltd/tiltd.conf (INI) over them,
// command-line options over both. A bad value in the file warns and falls back to
// the default, and so does every other problem of a line (unknown section or key,
// a repeated key: the later wins, a NUL byte); a bad value on the command line is
// an error (exit 2).
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace tiltd {

enum class backend_kind { iio, dummy, replay };

struct alarm_settings {
	std::string chip;        // gpiochip name, path, label or number; empty: no alarm
	std::string line;        // line name or offset
	double angle = 0.0;      // asserted beyond |pitch| or |roll| > angle (°); 0: off
	double hysteresis = 0.5; // released below angle - hysteresis (°)
	bool active_low = false;
	[[nodiscard]] bool enabled() const { return !chip.empty() && !line.empty() && angle > 0.0; }
	friend bool operator==(const alarm_settings &, const alarm_settings &) = default;
};

struct button_settings {
	std::string chip; // empty: no button
	std::string line;
	bool active_low = true;       // a switch to ground with a pull-up
	unsigned samples = 1000;      // level capture length
	unsigned debounce_ms = 50;    // edges closer than this to the last are ignored
	[[nodiscard]] bool enabled() const { return !chip.empty() && !line.empty(); }
	friend bool operator==(const button_settings &, const button_settings &) = default;
};

struct settings {
	// [sensor]
	backend_kind backend = backend_kind::iio;
	std::string uri = "local:";
	std::string device;            // IIO name/label/id; empty: auto
	double sample_rate = 1000.0;   // Hz; 0: keep the device's rate
	std::string replay_file;
	bool replay_paced = true;      // replay at the file's rate (else as fast as allowed)
	unsigned long dummy_seed = 1;
	std::string dummy_scenario;    // passed to the dummy backend as is
	// [output]
	double publish_rate = 10.0;    // Hz, maximum PropertiesChanged rate
	double deadband = 0.01;        // °, Pitch/Roll/Accuracy republished beyond this
	unsigned averaging = 100;      // samples in the mean
	// [calibration]
	std::string state_dir = "/var/lib/tiltd";
	double capture_timeout = 10.0; // s of motion before NotStationary
	bool offset_tracking = true;   // in-service offset tracking (offset_tracking.hpp)
	// [alarm], [button]
	alarm_settings alarm;
	button_settings button;

	friend bool operator==(const settings &, const settings &) = default;
};

// A value given on the command line that cannot be used.
class config_error : public std::runtime_error {
public:
	using std::runtime_error::runtime_error;
};

// "section.key" → value, as given on the command line.
using overrides = std::map<std::string, std::string>;

// The file tiltd reads without --config; it may be absent.
inline constexpr const char *default_config_path = "/etc/tiltd/tiltd.conf";
// A configuration file larger than this is refused (it is a few kB).
inline constexpr std::uintmax_t max_config_bytes = 1024 * 1024;

// Every key tiltd knows, "section.key", for documentation and --help.
[[nodiscard]] const std::vector<std::string> &config_keys();

// Settings from INI text (may be empty) and command-line overrides. Problems in
// the text are appended to `warnings` ("…, ignoring"); a bad override throws
// config_error naming the option and why.
[[nodiscard]] settings resolve_settings(const std::string &ini_text, const overrides &cli,
					std::vector<std::string> &warnings);

// Reads the file. A missing default_config_path is no error (defaults apply), nor
// is the null device (--config=/dev/null: no file); any other missing path, a
// directory, FIFO or other device, or a file over max_config_bytes throws
// config_error; an unreadable file is a warning.
[[nodiscard]] settings load_settings(const std::string &path, const overrides &cli,
				     std::vector<std::string> &warnings);

[[nodiscard]] const char *to_string(backend_kind k);

} // namespace tiltd
