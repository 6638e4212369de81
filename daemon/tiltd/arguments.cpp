// SPDX-License-Identifier: MIT
#include "arguments.hpp"

#include "bus_errors.hpp"
#include "tilt/error.hpp"

namespace tiltd {

tilt::position parse_capture_position(const std::string &position)
{
	try {
		return tilt::parse_position(position);
	} catch (const tilt::error &e) {
		throw bus_error(error_invalid_argument, std::string("position: ") + e.what());
	}
}

void check_capture_samples(unsigned samples)
{
	if (samples < capture_samples_min || samples > capture_samples_max)
		throw bus_error(error_invalid_argument,
				"samples: " + std::to_string(samples) + " is outside " +
					std::to_string(capture_samples_min) + ".." +
					std::to_string(capture_samples_max));
}

tilt::calibration_method parse_compute_method(const std::string &method)
{
	try {
		return tilt::parse_calibration_method(method);
	} catch (const tilt::error &e) {
		throw bus_error(error_invalid_argument, std::string("method: ") + e.what());
	}
}

} // namespace tiltd
