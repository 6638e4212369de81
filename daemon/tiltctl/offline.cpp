// SPDX-License-Identifier: MIT
// Offline subcommands: budget, simulate, calibrate, replay. (Being written.)
#include "commands.hpp"

namespace tiltctl {
void add_offline_commands(CLI::App &, context &) {}
} // namespace tiltctl
