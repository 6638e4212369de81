// SPDX-License-Identifier: MIT
// A capture file reduced to the mean of one orientation, through the same
// orientation_capture tiltd feeds from its event loop.
#pragma once

#include <cstddef>
#include <string>

#include "tilt/capture.hpp"

namespace tiltctl {

// Which part the files of one calibration come from. Empty fields are learnt from
// the first file; every later file must agree.
struct part_of_captures {
	std::string model;
	std::string serial;
	unsigned accel_axes = 0; // 0: not known yet
};

// `position` overrides the file's "# position=" metadata; `samples` 0 means every
// row. Throws tilt::csv_error / tilt::calibration_error naming the file.
[[nodiscard]] tilt::capture_result reduce_capture_file(const std::string &path,
						       const std::string &position,
						       std::size_t samples, part_of_captures &part);

} // namespace tiltctl
