// SPDX-License-Identifier: MIT
// What the offline subcommands share: checking option values and naming parts.
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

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
// The one number under `key` (pitch_deg of a simulated capture); none when the
// key is absent or holds anything else.
[[nodiscard]] std::optional<double> metadata_number(const tilt::capture_metadata &meta,
						    std::string_view key);

// CLI11 reads "--name=" as "--name" and takes the next argument for its value,
// even another option ("--angles= --seed 3" set --angles to "--seed"). No text
// value of ours starts with "--" (negative numbers have one dash), so such a value
// is refused as a usage error; so is one starting with "=" ("-o=FILE" gives a short
// option the value "=FILE"). Call after the options are added.
void refuse_options_as_values(CLI::App &cmd);

// usage_error naming the first option given with an empty value, unless it is
// one of `may_be_empty` (long names, "--angles"): an empty -o or -c is a mistake,
// never "no file".
void refuse_empty_values(const CLI::App &cmd, std::initializer_list<std::string_view> may_be_empty = {});

// Shortest decimal that reads back exactly.
[[nodiscard]] std::string format_number(double v);

} // namespace tiltctl
