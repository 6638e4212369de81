// SPDX-License-Identifier: MIT
// What the online subcommands share: running a command body with D-Bus errors
// turned into exit codes, and formatting values for people.
#pragma once

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace tiltctl {

// Runs `body`; a bus_error, a cancelled prompt or a tilt::error is reported on
// stderr ("tiltctl: <D-Bus error name>: <message>") and becomes ctx.result.
void run_online(context &ctx, const std::function<void()> &body);

// A property value for a human: numbers with up to `digits` significant digits,
// NaN as "n/a", booleans as yes/no, strings bare, containers as compact JSON.
std::string format_value(const nlohmann::json &v, int digits = 6);

// Prints one JSON document on stdout (NaN as null).
void print_json(const nlohmann::json &v);

// tiltctl cal ..., tiltctl export, tiltctl import (calibration_commands.cpp).
void add_calibration_commands(CLI::App &app, context &ctx);
// tiltctl measure (measure_command.cpp).
void add_measure_command(CLI::App &app, context &ctx);

} // namespace tiltctl
