// SPDX-License-Identifier: MIT
// Questions to the operator on stderr, answers from stdin. With --yes nothing
// waits: the instruction is still printed, so a log shows what was assumed.
#pragma once

#include <stdexcept>
#include <string>

namespace tiltctl {

// "<instruction>, then press Enter". Throws prompt_cancelled at end of input.
void wait_for_enter(const std::string &instruction, bool yes);
// "<question> [y/N]"; true for y/yes. Throws prompt_cancelled at end of input.
bool confirm(const std::string &question, bool yes);

class prompt_cancelled : public std::runtime_error {
public:
	using std::runtime_error::runtime_error;
};

} // namespace tiltctl
