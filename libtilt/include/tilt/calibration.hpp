// SPDX-License-Identifier: MIT
// The calibration of one part: plain coefficients (what the store keeps) and how
// they correct a raw accelerometer reading. The fits that produce them live in
// flip.hpp, temperature.hpp, six_position.hpp and linearity.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

// p(x) = a·x² + b·x + c
struct quadratic {
	double a = 0.0;
	double b = 0.0;
	double c = 0.0;
	[[nodiscard]] constexpr double operator()(double x) const { return (a * x + b) * x + c; }
	friend constexpr bool operator==(const quadratic &, const quadratic &) = default;
};

// Per axis, as functions of dT = T - reference_temperature (°C):
//   offset(dT) in g  (c = offset at the reference temperature)
//   gain(dT), unitless, ideal 1 (c = gain at the reference temperature)
// Without temperature compensation a and b are 0.
struct axis_calibration {
	quadratic offset{0.0, 0.0, 0.0};
	quadratic gain{0.0, 0.0, 1.0};
	// Linearity residual removed after offset/gain/cross-axis:
	//   a_corrected = a - (k2·a² + k3·a³), a in g
	double k2 = 0.0;
	double k3 = 0.0;
	friend constexpr bool operator==(const axis_calibration &, const axis_calibration &) = default;
};

// Which steps produced this calibration (a bit set, stored by name).
enum calibration_step : std::uint32_t {
	step_zero = 1u << 0,          // single-point 0 g offset
	step_flip = 1u << 1,          // two-point ±1g: offset and gain
	step_temp_offset = 1u << 2,   // three-point temperature compensation of the offset
	step_temp_gain = 1u << 3,     // gain over temperature (flip pairs at each point)
	step_six_position = 1u << 4,  // offset, gain, cross-axis by least squares
	step_linearity = 1u << 5,     // nonlinearity fitted from known angles
};

// What a calibration left of its captures on one axis at one expected value
// (calibrated mean − expected): the rms over the captures with that value.
struct residual_point {
	g_force expected{0.0};
	milli_g rms{0.0};
	friend constexpr bool operator==(const residual_point &, const residual_point &) = default;
};

// A reading within this distance of a residual point counts that point's residual.
inline constexpr g_force residual_window{0.25};
// Per axis, at most (one per position captured); more are not kept.
inline constexpr std::size_t max_residual_points = 256;

using matrix3 = std::array<std::array<double, 3>, 3>;
inline constexpr matrix3 identity3{{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};

struct calibration {
	std::string model;  // part the calibration belongs to, e.g. "adxc1501"
	std::string serial; // empty: made on an unidentified part (tilt/part_identity.hpp)
	unsigned accel_axes = 3;
	std::uint32_t steps = 0; // calibration_step bits; 0 = uncalibrated
	celsius reference_temperature{25.0};
	// Temperatures at which captures were taken: the live accuracy estimate grows
	// with the distance of the current temperature from them.
	std::vector<celsius> temperature_points;
	std::array<axis_calibration, 3> axis{};
	// Cross-axis sensitivity / misalignment, applied to the offset- and
	// gain-corrected vector: a = cross_axis · u. Identity unless six-position.
	matrix3 cross_axis = identity3;
	// RMS of the fit residuals of the captures (mg): what the calibration could not
	// explain, an input to the accuracy estimate.
	milli_g residual_rms{0.0};
	// The same residuals per axis and expected value, ordered by expected value:
	// a fit leaves different residuals in different places (a linearity term
	// fitted within the angle captures' span is extrapolated to ±1 g), and a
	// reading sees those near it. Empty in a file written before they were kept.
	std::array<std::vector<residual_point>, 3> residuals{};
	std::string created; // ISO 8601 UTC time of computation

	[[nodiscard]] bool calibrated() const { return steps != 0; }

	// The fit residual for a reading of `a` on axis i: the rms of the points
	// within residual_window of a, or of the nearest point when none is;
	// residual_rms when the axis has no points.
	[[nodiscard]] milli_g residual_near(unsigned i, g_force a) const;

	// Correct one accelerometer vector measured at temperature t. Axes beyond
	// accel_axes are returned as 0 g. Pure, no allocation: the hot path.
	[[nodiscard]] std::array<g_force, 3> apply(const std::array<g_force, 3> &raw,
						   celsius t) const;

	friend bool operator==(const calibration &, const calibration &) = default;
};

// "zero+flip+temp-offset" etc.; the names the store and D-Bus use.
[[nodiscard]] std::string steps_to_string(std::uint32_t steps);
// Throws tilt::calibration_error naming an unknown step.
[[nodiscard]] std::uint32_t steps_from_string(const std::string &names);

} // namespace tilt
