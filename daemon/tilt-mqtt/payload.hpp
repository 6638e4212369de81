// SPDX-License-Identifier: MIT
// The JSON of one reading on <prefix>/reading, from tiltd's property values:
//   {"pitch": 5.0123, "roll": -2.9811, "accuracy": 0.4102, "temperature": 25.13,
//    "yaw_rate": 0.002, "stationary": true, "averaging": 100,
//    "time": "2026-12-15T18:09:13.123456Z", "timestamp_us": 1765822153123456,
//    "sensor_state": "running", "calibration": "zero", "sensor": "adxc1501 ...",
//    "units": {"pitch": "deg", "roll": "deg", "accuracy": "deg",
//              "temperature": "Cel", "yaw_rate": "deg/s"},
//    "accuracy_confidence": 0.99}
// Units are UCUM codes (as SenML uses). A value tiltd has not got (NaN: no
// reading) is null, so is the time of a reading without a timestamp; with tiltd
// off the bus sensor_state is "unavailable" and every reading value null.
#pragma once

#include <cstdint>
#include <string>

#include "property_values.hpp"

namespace tilt_mqtt {

// The readings are rounded to what they can mean: 0.0001° (angles, Accuracy),
// 0.01 °C, 0.001 °/s; past that is noise and bytes on a metered link.
[[nodiscard]] std::string reading_payload(const tiltd::property_values &v, bool tiltd_present);

// µs since the epoch as RFC 3339 UTC with microseconds: "2023-11-14T22:13:20.123456Z".
[[nodiscard]] std::string rfc3339_utc(std::uint64_t epoch_us);

// What sensor_state says while tiltd is not on the bus.
inline constexpr const char *tiltd_unavailable = "unavailable";

} // namespace tilt_mqtt
