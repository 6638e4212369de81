// SPDX-License-Identifier: MIT
// tiltctl's subcommands register themselves here: offline.cpp works on files and
// the simulated sensor, online.cpp talks to tiltd over D-Bus.
#pragma once

#include <stdexcept>

#include <CLI/CLI.hpp>

namespace tiltctl {

// Exit codes scripts can rely on.
enum exit_code : int {
	exit_ok = 0,
	exit_failure = 1,     // the operation failed (bad file, calibration refused, ...)
	exit_usage = 2,       // bad command line
	exit_unavailable = 3, // tiltd not running / no sensor
	exit_denied = 4,      // not permitted (calibration needs root or group tilt)
};

struct context {
	bool json = false;     // --json: machine-readable output on stdout
	int result = exit_ok;  // set by the subcommand that ran
};

// An argument value that parsed but makes no sense; exits with exit_usage.
class usage_error : public std::runtime_error {
public:
	using std::runtime_error::runtime_error;
};

void add_offline_commands(CLI::App &app, context &ctx);
void add_online_commands(CLI::App &app, context &ctx);

} // namespace tiltctl
