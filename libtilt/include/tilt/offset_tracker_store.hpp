// SPDX-License-Identifier: MIT
// The offset tracker's state on disk: the stationary periods it keeps and its
// counters, as JSON like the calibration store (versioned, CRC-32, written
// atomically through atomic_file), bound to the part and to the calibration it
// tracks. The estimate itself is not stored: it is a pure function of the periods
// and is recomputed on load, so a restored tracker corrects exactly as the saved
// one did (with the same configuration).
//
// Format (version 1), "crc32" last:
//   {
//     "format": "tilt-offset-tracker", "version": 1,
//     "model": "adxc1501", "serial": "1234", "accel_axes": 3,
//     "calibration_crc32": "89abcdef",     (the calibration it tracks, see below)
//     "periods_seen": 812, "periods_rejected": 3,
//     "periods": [[t_c, x_g, y_g, z_g, samples], …],   (band by band, oldest first)
//     "crc32": "01234567"
//   }
// crc32 (zlib) covers the sorted-key dump without "crc32", as in store.hpp.
// "calibration_crc32" is the CRC-32 of the calibration's store text
// (to_json_text): a state made under another calibration is not this one's —
// the offsets it measured are relative to that calibration.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "tilt/calibration.hpp"
#include "tilt/offset_tracker.hpp"

namespace tilt {

inline constexpr std::string_view tracker_format_tag = "tilt-offset-tracker";
inline constexpr int tracker_format_version = 1;
inline constexpr std::size_t max_tracker_bytes = std::size_t{1} << 20;

// What a state belongs to. model and serial are compared exactly ("" is an
// unidentified part, whose state only an unidentified part may use).
struct tracker_binding {
	std::string model;
	std::string serial;
	unsigned accel_axes = 3;
	std::string calibration_crc32;
	friend bool operator==(const tracker_binding &, const tracker_binding &) = default;
};

// The binding of a part's tracker under calibration `cal` (the part's model and
// serial as its sensor reports them).
[[nodiscard]] tracker_binding binding_for(const std::string &model, const std::string &serial,
					  const calibration &cal);
// The CRC-32 of cal's store text, 8 hex digits.
[[nodiscard]] std::string calibration_fingerprint(const calibration &cal);

[[nodiscard]] std::string tracker_to_json_text(const offset_tracker &t, const tracker_binding &b);

enum class tracker_load_status {
	loaded,            // the state is this part's under this calibration
	missing,           // no file: start afresh
	other_calibration, // this part's, but of another calibration: start afresh
};

struct tracker_load_result {
	tracker_load_status status = tracker_load_status::missing;
	std::string calibration_crc32; // of the file, for other_calibration's message
};

// Parse and check everything (UTF-8, format, version, checksum, part, axes,
// ranges) and restore `into` (its configuration kept). A state of another part,
// corrupt or of another version throws store_error saying which; `into` is then
// untouched. `source` names the text in messages.
tracker_load_result tracker_from_json_text(std::string_view text, const tracker_binding &expect,
					   offset_tracker &into,
					   std::string_view source = "offset tracker state");

// Atomic and durable, as save_calibration(); store_error on failure (the previous
// file intact), not_durable_error when only the directory sync failed.
void save_tracker_state(const std::filesystem::path &path, const offset_tracker &t,
			const tracker_binding &b);
// A missing file is status missing (into reset); anything else unreadable throws.
tracker_load_result load_tracker_state(const std::filesystem::path &path,
				       const tracker_binding &expect, offset_tracker &into);

} // namespace tilt
