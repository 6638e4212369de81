// SPDX-License-Identifier: MIT
// The calibration store: one JSON file per part, versioned and checksummed, written
// atomically. A file that is missing, damaged, of another version or of another part
// is refused with a tilt::store_error saying exactly what is wrong; it is never used
// silently.
//
// Format (version 2), keys in this order on disk, "crc32" last:
//   {
//     "format": "tilt-calibration", "version": 2,
//     "model": "adxc1501", "serial": "1234", "accel_axes": 3,  ("" : unknown)
//     "steps": "flip+temp-offset",              (names of steps_to_string)
//     "reference_temperature_c": 25.0,
//     "temperature_points_c": [-40.0, 25.0, 105.0],
//     "axes": { "x": { "offset_g": {"a":…,"b":…,"c":…}, "gain": {"a":…,"b":…,"c":…},
//                      "k2": …, "k3": …,
//                      "residuals": [{"expected_g": -1.0, "rms_mg": 0.3}, …] },
//              "y": {…}, "z": {…} },
//       ("residuals": calibration::residuals, ascending expected_g, only when the
//        axis has any. Version 1 has none; a calibration without any is written
//        as version 1, byte for byte as before version 2, so existing files and
//        the offset tracker's fingerprint of them do not change)
//     "cross_axis": [[…,…,…],[…,…,…],[…,…,…]],
//     "residual_rms_mg": 0.4,
//     "created": "2024-05-01T12:00:00Z",
//     "crc32": "89abcdef"
//   }
// crc32 (zlib, 8 lower-case hex digits) covers the canonical serialization of the
// object without "crc32": nlohmann::json::dump() with no indentation, keys sorted.
// Numbers are written with round-trip precision, so load(save(c)) == c exactly.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "tilt/calibration.hpp"
#include "tilt/part_identity.hpp"

namespace tilt {

inline constexpr std::string_view calibration_format_tag = "tilt-calibration";
inline constexpr int calibration_format_version = 2; // the newest; 1 and 2 are read
inline constexpr int calibration_format_oldest = 1;  // written when it holds the content
// A calibration is about 2 KiB; a larger file is refused unread (1 MiB).
inline constexpr std::size_t max_calibration_bytes = std::size_t{1} << 20;

// Serialize; throws store_error for a calibration that could not be read back
// (non-finite numbers, values out of range).
[[nodiscard]] std::string to_json_text(const calibration &cal);

// Parse and check everything: UTF-8, format, version, checksum, part,
// completeness, ranges, and that "steps" names exactly what the coefficients hold
// (an offset needs zero, flip or six-position; a gain flip or six-position;
// cross-axis terms six-position; tempcos temp-offset/temp-gain; k2/k3 linearity;
// and each step claimed needs its coefficients). `source` names the text in
// messages (a path, "<stdin>").
// `part` is the part the calibration is for: one that check_part_identity()
// refuses throws store_error "wrong part: <its reason>"; an unverifiable one is
// returned (the caller warns, see tilt/part_identity.hpp). nullopt skips the
// check: inspection only, never to apply the calibration.
[[nodiscard]] calibration from_json_text(std::string_view text,
					 const std::optional<part_identity> &part = std::nullopt,
					 std::string_view source = "calibration");

// Write atomically and durably (tilt/atomic_file.hpp): a temp file of a unique
// name in the same directory, fsync, rename over `path`, fsync the directory. On
// failure the previous file is intact, the temp file is gone and store_error says
// what failed. A `path` that is a directory, FIFO or device is refused. Only the
// directory sync failing after the rename throws not_durable_error instead: the
// new file is in place.
void save_calibration(const std::filesystem::path &path, const calibration &cal);

// Reads only a regular file of at most max_calibration_bytes: a FIFO, a device
// or a directory is refused with store_error, without blocking on it.
// `part` as for from_json_text().
[[nodiscard]] calibration load_calibration(const std::filesystem::path &path,
					   const std::optional<part_identity> &part);
[[nodiscard]] calibration load_calibration(const std::filesystem::path &path,
					   const std::string &model, const std::string &serial);

} // namespace tilt
