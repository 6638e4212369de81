// SPDX-License-Identifier: MIT
// What a calibration report says, as one JSON document: the part, the method, each
// axis's offset and gain over temperature (the fitted curve and the points the
// captures give), the linearity residuals, the error budget and, from replayed
// captures of known angles, the errors beside the Accuracy claimed. report_page
// writes it as HTML; the plots draw from it as it is.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilt/calibration.hpp"

namespace tiltctl {

// The operating range the curves are drawn over (°C), the part's.
inline constexpr double report_t_min = -40.0;
inline constexpr double report_t_max = 105.0;

struct report_inputs {
	std::string calibration_path;
	tilt::calibration cal;
	// Capture files: those with "# position=" are calibration captures (points of
	// the fits), those with "# pitch_deg=" and "# roll_deg=" are replayed through
	// the pipeline with the calibration (the error histogram).
	std::vector<std::string> captures;
	std::size_t average = 100; // samples per reading of a replay
};

// Throws usage_error for a capture that is neither kind, tilt::error (csv_error,
// store_error "wrong part") for one that cannot be read or is another part's.
[[nodiscard]] nlohmann::json build_report(const report_inputs &in);

} // namespace tiltctl
