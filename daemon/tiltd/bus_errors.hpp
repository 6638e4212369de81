// SPDX-License-Identifier: MIT
// Method code throws bus_error with one of the named errors of org.tiltd.Tilt1
// (tilt1::error, tilt1_api.hpp); bus_guard() turns it into the error reply.
#pragma once

#include <stdexcept>
#include <string>

#include "tilt1_api.hpp"

namespace tiltd {

namespace error = tilt1::error;
// The spelling of arguments.cpp.
inline constexpr const char *error_invalid_argument = error::invalid_argument;

class bus_error : public std::runtime_error {
public:
	bus_error(const char *name, const std::string &message)
		: std::runtime_error(message), name_(name) {}
	[[nodiscard]] const char *name() const { return name_; }

private:
	const char *name_;
};

} // namespace tiltd
