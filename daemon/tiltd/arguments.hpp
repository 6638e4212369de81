// SPDX-License-Identifier: MIT
// Validation of the Calibration methods' arguments. Every refusal is a bus_error
// org.tiltd.Error.InvalidArgument naming the argument and why; nothing is clamped.
#pragma once

#include <string>

#include "tilt/calibrate.hpp"
#include "tilt/capture.hpp"

namespace tiltd {

inline constexpr unsigned capture_samples_min = 16;
inline constexpr unsigned capture_samples_max = 100000;

[[nodiscard]] tilt::position parse_capture_position(const std::string &position);
void check_capture_samples(unsigned samples);
[[nodiscard]] tilt::calibration_method parse_compute_method(const std::string &method);

} // namespace tiltd
