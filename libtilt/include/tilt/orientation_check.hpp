// SPDX-License-Identifier: MIT
// Is a capture what its label claims? A part within its specification reads, in a
// known position, the expected vector give or take its specified errors; a mean
// farther off than that was not taken in that position (held tilted, or the label
// is wrong), and calibrating from it would bake the tilt into the offsets. The
// tolerance of axis i at expected reading e (g), from the error model's limits
// (part_model.hpp: Table 1 of the ADXC150x):
//   initial offset + total offset variation      15 + 50 mg (at any temperature)
//   + sensitivity · |e_i|                         30 mg at ±1 g
//   + nonlinearity · 4/3                          its largest value within ±1 g
//   + cross_axis · Σ_{j≠i} |e_j|                  1 mg
//   + 6 · σ / √n                                  noise of the mean, σ the larger
//                                                 of the specified and measured rms
// About 80 mg (4.6°) on a 0 g axis, 110 mg on a ±1 g one: tens of mg, where a
// fixed 0.3 g would let a part 17° off level pass as level.
#pragma once

#include <cstddef>

#include "tilt/calibrate.hpp"
#include "tilt/capture.hpp"
#include "tilt/error.hpp"
#include "tilt/part_model.hpp"
#include "tilt/units.hpp"

namespace tilt {

// A capture that does not match its position: named apart from the other
// calibration errors, so tiltd can report it under its own name.
class implausible_capture_error : public calibration_error {
public:
	using calibration_error::calibration_error;
};

// The largest |mean − expected| (g) on `axis` that a part within `limits` can
// show in `capture`'s position, with its sample count and measured noise.
[[nodiscard]] g_force orientation_tolerance(const capture_result &capture, std::size_t axis,
					    const error_model &limits = {});

// Throws implausible_capture_error naming the position, the axis, what it read,
// what was expected and by how much it is off, for the first of the `axes`
// accelerometer axes that is farther off than its tolerance (or not finite).
void check_orientation(const capture_result &capture, unsigned axes,
		       const error_model &limits = {});

} // namespace tilt
