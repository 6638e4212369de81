// SPDX-License-Identifier: MIT
// Online subcommands, the client of tiltd over D-Bus. (Being written.)
#include "commands.hpp"

namespace tiltctl {
void add_online_commands(CLI::App &, context &) {}
} // namespace tiltctl
