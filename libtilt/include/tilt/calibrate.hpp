// SPDX-License-Identifier: MIT
// The calibration planner: from the captures taken (position, mean, temperature)
// and a method, compute a complete tilt::calibration, or say exactly which
// capture is missing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tilt/calibration.hpp"
#include "tilt/capture.hpp"
#include "tilt/part_model.hpp"
#include "tilt/units.hpp"

namespace tilt {

enum class calibration_method {
	automatic,    // the best the captures allow: six-position > flip > zero
	zero,         // single-point 0 g offset from a level capture
	flip,         // ±1 g flip per axis
	six_position, // least squares over ±x, ±y, ±z (3-axis parts)
};

// "auto", "zero", "flip", "six-position"; throws calibration_error otherwise.
[[nodiscard]] calibration_method parse_calibration_method(std::string_view name);
[[nodiscard]] std::string to_string(calibration_method m);

struct calibrate_options {
	calibration_method method = calibration_method::automatic;
	std::string model;
	std::string serial;
	unsigned accel_axes = 3;
	// Captures within ± this of each other form one temperature point.
	celsius cluster_tolerance{3.0};
	// The part's specified limits (default: Table 1 of the ADXC150x). A capture
	// farther from its position's expected vector than they allow (any axis, see
	// orientation_check.hpp) is refused with implausible_capture_error.
	error_model limits{};
	// ISO 8601 time stored in `created`; empty means now (UTC).
	std::string created;
};

// One temperature point found by clustering the captures.
struct temperature_cluster {
	celsius temperature;             // mean of its captures' temperatures
	std::vector<std::size_t> members; // indices into the capture list
};

// Temperature points in ascending order.
[[nodiscard]] std::vector<temperature_cluster>
cluster_temperatures(const std::vector<capture_result> &captures, celsius tolerance);

// Throws tilt::calibration_error naming what is missing or inconsistent, and its
// subclass implausible_capture_error for a capture that does not match its
// position. Captures without a measured temperature (temperature_known false)
// calibrate at no temperature point: no compensation, temperature_points empty;
// mixing them with measured ones is refused.
[[nodiscard]] calibration calibrate(const std::vector<capture_result> &captures,
				    const calibrate_options &options);

// The rms (mg) over all captures and axes of calibration-corrected mean minus the
// position's expected vector: what the calibration does not explain.
[[nodiscard]] milli_g capture_residual_rms(const calibration &cal,
					   const std::vector<capture_result> &captures);

// The same residuals per axis and expected value (calibration::residuals): one
// point per position the captures held, ordered by expected value.
[[nodiscard]] std::array<std::vector<residual_point>, 3>
capture_residuals(const calibration &cal, const std::vector<capture_result> &captures);

} // namespace tilt
