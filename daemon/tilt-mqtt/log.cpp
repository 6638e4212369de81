// SPDX-License-Identifier: MIT
#include "log.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace tilt_mqtt {

namespace {
int max_priority = LOG_INFO;
} // namespace

void log_set_max_priority(int priority) { max_priority = priority; }

void log_message(int priority, std::string_view message) noexcept
{
	if (priority > max_priority)
		return;
	try {
		std::string line;
		if (std::getenv("JOURNAL_STREAM")) {
			line = "<" + std::to_string(priority) + ">";
		} else {
			line = "tilt-mqtt: ";
			if (priority <= LOG_ERR)
				line += "error: ";
			else if (priority == LOG_WARNING)
				line += "warning: ";
		}
		line += message;
		line += '\n';
		std::fwrite(line.data(), 1, line.size(), stderr);
	} catch (...) {
		// Out of memory while logging: nothing sensible is left to do.
	}
}

} // namespace tilt_mqtt
