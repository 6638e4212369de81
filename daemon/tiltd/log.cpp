// SPDX-License-Identifier: MIT
#include "log.hpp"

#include <cstdio>
#include <cstdlib>
#include <vector>

#include <sys/uio.h>
#include <systemd/sd-journal.h>

namespace tiltd {

namespace {
log_target target = log_target::automatic;
int max_priority = LOG_INFO;

bool use_journal()
{
	if (target == log_target::automatic)
		return std::getenv("JOURNAL_STREAM") != nullptr;
	return target == log_target::journal;
}

const char *priority_prefix(int p)
{
	switch (p) {
	case LOG_EMERG:
	case LOG_ALERT:
	case LOG_CRIT:
	case LOG_ERR:
		return "error: ";
	case LOG_WARNING:
		return "warning: ";
	default:
		return "";
	}
}
} // namespace

void log_set_target(log_target t) { target = t; }
void log_set_max_priority(int priority) { max_priority = priority; }

void log_message(int priority, std::string_view message, const log_field *fields,
		 std::size_t nfields) noexcept
{
	if (priority > max_priority)
		return;
	try {
		if (use_journal()) {
			std::vector<std::string> items;
			items.reserve(3 + nfields);
			items.push_back("MESSAGE=" + std::string(message));
			items.push_back("PRIORITY=" + std::to_string(priority));
			items.push_back("SYSLOG_IDENTIFIER=tiltd");
			for (std::size_t i = 0; i < nfields; ++i)
				items.push_back(std::string(fields[i].name) + "=" +
						std::string(fields[i].value));
			std::vector<iovec> iov(items.size());
			for (std::size_t i = 0; i < items.size(); ++i)
				iov[i] = {items[i].data(), items[i].size()};
			if (sd_journal_sendv(iov.data(), static_cast<int>(iov.size())) >= 0)
				return;
		}
		std::string line = "tiltd: ";
		line += priority_prefix(priority);
		line += message;
		for (std::size_t i = 0; i < nfields; ++i) {
			line += ' ';
			line += fields[i].name;
			line += '=';
			line += fields[i].value;
		}
		line += '\n';
		std::fwrite(line.data(), 1, line.size(), stderr);
	} catch (...) {
		// Out of memory while logging: nothing sensible is left to do.
	}
}

} // namespace tiltd
