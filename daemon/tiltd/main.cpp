// SPDX-License-Identifier: MIT
// tiltd: publishes the inclination of the vehicle on D-Bus (org.tiltd.Tilt1).
// main only parses the command line and wires the manager up.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "config.hpp"
#include "log.hpp"
#include "manager.hpp"

int main(int argc, char **argv)
{
	using namespace tiltd;
	CLI::App app{"tiltd: vehicle inclination from an accelerometer/gyroscope combo sensor, "
		     "on D-Bus as org.tiltd.Tilt1"};
	startup st;
	std::string bus = "system";
	std::string log = "auto";
	bool verbose = false;
	app.add_option("--config", st.config_path, "Configuration file (INI)")->capture_default_str();
	app.add_option("--bus", bus, "Bus to serve on")
		->check(CLI::IsMember({"system", "session"}))
		->capture_default_str();
	app.add_option("--bus-address", st.bus_address, "Serve on the bus at this address (tests)");
	app.add_option("--log", log, "Where to log")
		->check(CLI::IsMember({"auto", "journal", "stderr"}))
		->capture_default_str();
	app.add_flag("-v,--verbose", verbose, "Log debug messages");

	// Every setting of the file can be given on the command line, where it wins.
	struct cli_setting {
		const char *flag;
		const char *key;
		const char *help;
	};
	static const cli_setting table[] = {
		{"--backend", "sensor.backend", "iio, dummy or replay"},
		{"--uri", "sensor.uri", "libiio context URI (local:, ip:HOST, usb:)"},
		{"--device", "sensor.device", "IIO device name, label or id (default: auto)"},
		{"--sample-rate", "sensor.sample_rate", "Sensor output data rate, Hz (0: keep)"},
		{"--replay-file", "sensor.replay_file", "CSV capture for the replay backend"},
		{"--replay-paced", "sensor.replay_paced", "Replay at the file's rate (yes/no)"},
		{"--dummy-seed", "sensor.dummy_seed", "Seed of the simulated part"},
		{"--dummy-scenario", "sensor.dummy_scenario",
		 "Scenario of the simulated part, comma-separated: demo, pitch=DEG, roll=DEG, "
		 "gravity=X:Y:Z, temp=C, ramp=C_PER_MIN, vibration=G@HZ, axes=2|3, loss=S, "
		 "duration=S, steps=P1/P2/... (level, +x, -x, +y, -y, +z, -z, angle:DEG; "
		 "SIGUSR1 turns the part to the next), temps=C1/C2/... (SIGUSR2: the next)"},
		{"--publish-rate", "output.publish_rate", "Maximum PropertiesChanged rate, Hz"},
		{"--deadband", "output.deadband", "Republish angles moved by more than this, degrees"},
		{"--averaging", "output.averaging", "Samples in the mean"},
		{"--state-dir", "calibration.state_dir", "Directory of calibration.json"},
		{"--capture-timeout", "calibration.capture_timeout", "Seconds of motion before a capture fails"},
		{"--offset-tracking", "calibration.offset_tracking", "Track the offset in service (yes/no)"},
		{"--alarm-chip", "alarm.chip", "GPIO chip of the slope alarm output"},
		{"--alarm-line", "alarm.line", "GPIO line (name or offset) of the alarm"},
		{"--alarm-angle", "alarm.angle", "Alarm beyond this |pitch| or |roll|, degrees"},
		{"--alarm-hysteresis", "alarm.hysteresis", "Alarm released this far below, degrees"},
		{"--alarm-active-low", "alarm.active_low", "Alarm line is active low (yes/no)"},
		{"--button-chip", "button.chip", "GPIO chip of the level button"},
		{"--button-line", "button.line", "GPIO line (name or offset) of the button"},
		{"--button-active-low", "button.active_low", "Button is active low (yes/no)"},
		{"--button-samples", "button.samples", "Samples of the button's level capture"},
		{"--button-debounce-ms", "button.debounce_ms", "Button debounce, ms"},
	};
	app.footer("Signals: SIGTERM/SIGINT stop; SIGHUP re-reads the configuration and the stored "
		   "calibration; with the dummy backend SIGUSR1 turns the simulated part to the next "
		   "of its steps= positions (a 400 ms turn, then still) and SIGUSR2 moves its die "
		   "temperature to the next of its temps= (over 1.5 s).");
	std::vector<std::pair<CLI::Option *, std::string>> given;
	static std::string values[std::size(table)];
	for (std::size_t i = 0; i < std::size(table); ++i)
		given.emplace_back(app.add_option(table[i].flag, values[i], table[i].help), table[i].key);

	try {
		app.parse(argc, argv);
	} catch (const CLI::ParseError &e) {
		const int rc = app.exit(e);
		return rc == 0 ? 0 : 2;
	}

	log_set_target(log == "journal"  ? log_target::journal
		       : log == "stderr" ? log_target::stderr_
					 : log_target::automatic);
	if (verbose)
		log_set_max_priority(LOG_DEBUG);
	for (std::size_t i = 0; i < given.size(); ++i)
		if (given[i].first->count() > 0)
			st.cli[given[i].second] = values[i];
	if (!st.bus_address.empty())
		st.bus = bus_kind::address;
	else
		st.bus = bus == "session" ? bus_kind::session : bus_kind::system;

	std::vector<std::string> warnings;
	try {
		st.initial = load_settings(st.config_path, st.cli, warnings);
	} catch (const config_error &e) {
		std::fprintf(stderr, "tiltd: %s\n", e.what());
		return 2;
	}
	for (const auto &w : warnings)
		log_warning(w);

	try {
		manager m(std::move(st));
		return m.run();
	} catch (const std::exception &e) {
		log_error(std::string("Failed to start: ") + e.what());
		return 1;
	}
}
