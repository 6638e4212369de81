// SPDX-License-Identifier: MIT
// Logging to stderr: under systemd each line starts with its syslog priority
// (<3>, <4>, ...), which journald reads as the entry's priority; on a terminal a
// plain "tilt-mqtt: error: ..." line. Never throws: it is called from C callbacks.
#pragma once

#include <string_view>

#include <syslog.h>

namespace tilt_mqtt {

// Messages above this priority (LOG_DEBUG is 7) are dropped; default LOG_INFO.
void log_set_max_priority(int priority);

void log_message(int priority, std::string_view message) noexcept;

inline void log_error(std::string_view m) noexcept { log_message(LOG_ERR, m); }
inline void log_warning(std::string_view m) noexcept { log_message(LOG_WARNING, m); }
inline void log_notice(std::string_view m) noexcept { log_message(LOG_NOTICE, m); }
inline void log_info(std::string_view m) noexcept { log_message(LOG_INFO, m); }
inline void log_debug(std::string_view m) noexcept { log_message(LOG_DEBUG, m); }

} // namespace tilt_mqtt
