// SPDX-License-Identifier: MIT
// The named errors of org.tiltd.Tilt1 (listed in org.tiltd.Tilt1.xml). Method code
// throws bus_error; the vtable glue turns it into an sd_bus_error reply.
#pragma once

#include <stdexcept>
#include <string>

namespace tiltd {

inline constexpr const char *error_invalid_argument = "org.tiltd.Error.InvalidArgument";
inline constexpr const char *error_busy = "org.tiltd.Error.Busy";
inline constexpr const char *error_no_sensor = "org.tiltd.Error.NoSensor";
inline constexpr const char *error_not_stationary = "org.tiltd.Error.NotStationary";
inline constexpr const char *error_cancelled = "org.tiltd.Error.Cancelled";
inline constexpr const char *error_not_enough_captures = "org.tiltd.Error.NotEnoughCaptures";
inline constexpr const char *error_invalid_calibration = "org.tiltd.Error.InvalidCalibration";
inline constexpr const char *error_nothing_pending = "org.tiltd.Error.NothingPending";
inline constexpr const char *error_store_failed = "org.tiltd.Error.StoreFailed";
inline constexpr const char *error_access_denied = "org.tiltd.Error.AccessDenied";

class bus_error : public std::runtime_error {
public:
	bus_error(const char *name, const std::string &message)
		: std::runtime_error(message), name_(name) {}
	[[nodiscard]] const char *name() const { return name_; }

private:
	const char *name_;
};

} // namespace tiltd
