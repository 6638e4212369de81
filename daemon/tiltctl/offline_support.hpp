// SPDX-License-Identifier: MIT
// What the offline subcommands share: checking option values and naming parts.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tilt/capture_file.hpp"

namespace tiltctl {

// "adxc1500" → 2 accelerometer axes, "adxc1501" → 3; usage_error otherwise.
[[nodiscard]] unsigned axes_of_model(std::string_view model);

// A comma-separated list of numbers ("25,85,-40"); usage_error naming the option.
[[nodiscard]] std::vector<double> parse_number_list(std::string_view text, std::string_view option);

// usage_error unless lo <= v <= hi and v is finite.
void require_range(std::string_view option, double v, double lo, double hi);

// The value of a "key=value" metadata comment, or empty.
[[nodiscard]] std::string metadata_value(const tilt::capture_metadata &meta, std::string_view key);

// Shortest decimal that reads back exactly.
[[nodiscard]] std::string format_number(double v);

} // namespace tiltctl
