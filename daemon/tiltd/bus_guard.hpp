// SPDX-License-Identifier: MIT
// The one place where C++ exceptions become sd_bus_error replies.
#pragma once

#include <cerrno>
#include <exception>
#include <new>
#include <string>

#include <systemd/sd-bus.h>

#include "bus_errors.hpp"
#include "log.hpp"

namespace tiltd {

template <class F>
int bus_guard(sd_bus_error *error, F &&f) noexcept
{
	try {
		return f();
	} catch (const bus_error &e) {
		return sd_bus_error_set(error, e.name(), e.what());
	} catch (const std::bad_alloc &) {
		return -ENOMEM;
	} catch (const std::exception &e) {
		log_error(std::string("Method failed: ") + e.what());
		return sd_bus_error_set(error, SD_BUS_ERROR_FAILED, e.what());
	} catch (...) {
		return sd_bus_error_set(error, SD_BUS_ERROR_FAILED, "internal error");
	}
}

} // namespace tiltd
