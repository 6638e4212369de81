// SPDX-License-Identifier: MIT
// Structured logging: to the journal under systemd (MESSAGE, PRIORITY and TILT_*
// fields), else to stderr. Never throws: it is called from C callbacks.
#pragma once

#include <string>
#include <string_view>

#include <syslog.h>

namespace tiltd {

enum class log_target { automatic, journal, stderr_ };

// automatic: the journal when stderr is connected to it ($JOURNAL_STREAM), else stderr.
void log_set_target(log_target t);
// Messages above this priority (LOG_DEBUG is 7) are dropped; default LOG_INFO.
void log_set_max_priority(int priority);

// An extra journal field, e.g. {"TILT_SENSOR", "adxc1501 1234"}. It owns its
// text: fields are built from temporaries (path.string()) that are gone by the
// time the message is written.
struct log_field {
	std::string name;
	std::string value;
};

void log_message(int priority, std::string_view message, const log_field *fields = nullptr,
		 std::size_t nfields = 0) noexcept;

inline void log_error(std::string_view m) noexcept { log_message(LOG_ERR, m); }
inline void log_warning(std::string_view m) noexcept { log_message(LOG_WARNING, m); }
inline void log_notice(std::string_view m) noexcept { log_message(LOG_NOTICE, m); }
inline void log_info(std::string_view m) noexcept { log_message(LOG_INFO, m); }
inline void log_debug(std::string_view m) noexcept { log_message(LOG_DEBUG, m); }

} // namespace tiltd
