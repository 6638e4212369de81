// SPDX-License-Identifier: MIT
// The offline subcommands, one file each: they work on files and the simulated
// sensor and never need tiltd. offline.cpp registers them.
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace tiltctl {

void add_budget_command(CLI::App &app, context &ctx);
void add_simulate_command(CLI::App &app, context &ctx);
void add_calibrate_command(CLI::App &app, context &ctx);
void add_replay_command(CLI::App &app, context &ctx);
void add_report_command(CLI::App &app, context &ctx);

// One JSON document on stdout; NaN and infinities become null so the output
// always parses.
void print_offline_json(const nlohmann::json &doc);

} // namespace tiltctl
