// SPDX-License-Identifier: MIT
// The mount matrix: how the sensor sits in the vehicle. vehicle = M · sensor, the
// IIO in_accel_mount_matrix convention, text form "a, b, c; d, e, f; g, h, i"
// (rows separated by ';').
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "tilt/calibration.hpp"
#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

// Throws tilt::error when the text is not nine numbers in three rows, or the
// matrix is not a rotation (orthonormal within 1e-3, determinant +1: a mirrored
// mount would flip the sign of one angle silently).
[[nodiscard]] matrix3 parse_mount_matrix(std::string_view text);
[[nodiscard]] std::string format_mount_matrix(const matrix3 &m);

[[nodiscard]] bool is_rotation(const matrix3 &m, double tolerance = 1e-3);

[[nodiscard]] std::array<g_force, 3> to_vehicle(const matrix3 &m, const std::array<g_force, 3> &a);

[[nodiscard]] matrix3 multiply(const matrix3 &a, const matrix3 &b);
[[nodiscard]] matrix3 transpose(const matrix3 &m);
// A rotation by angle about the sensor axis (right-handed).
[[nodiscard]] matrix3 rotation_about(axis ax, degrees angle);

} // namespace tilt
