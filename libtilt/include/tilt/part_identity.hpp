// SPDX-License-Identifier: MIT
// Which part a calibration belongs to, and the one rule that says whether a
// calibration may be used on a part.
//
// A part is its model ("adxc1501", or the IIO device name of another
// accelerometer) and its serial number. Either may be unknown, and unknown is
// always the empty string: a capture without '# model=' / '# serial=' lines, a
// replay of it, an IIO device without a serialnumber attribute and a calibration
// computed from any of them all say "" — never a placeholder like "unknown".
// A part is identified when it has a serial; a model alone does not tell two
// parts apart.
//
// The rule (check_part_identity), calibration → part:
//   models both known and different                  refused
//   identified → the same serial                     match
//   identified → another serial                      refused (names both serials)
//   identified → an unidentified part                refused
//   unidentified → an identified part                refused (it cannot be shown to
//                                                    be this part's: calibrate it)
//   unidentified → an unidentified part              unverifiable: may be used, and
//                                                    the caller warns that it cannot
//                                                    verify the part
#pragma once

#include <string>

namespace tilt {

struct calibration;

struct part_identity {
	std::string model;  // "" when unknown
	std::string serial; // "" when the part has none (or does not tell)

	[[nodiscard]] bool identified() const { return !serial.empty(); }
	bool operator==(const part_identity &) const = default;
};

// The identity a calibration was made on (its model and serial fields).
[[nodiscard]] part_identity identity_of(const calibration &cal);

// For messages: "adxc1501 serial 4711", "adxc1501 (no serial)", "a part of
// unknown model, serial 4711", "an unidentified part".
[[nodiscard]] std::string describe(const part_identity &part);

enum class identity_verdict {
	match,        // the calibration was made on this part
	unverifiable, // neither has a serial: usable, with a warning
	refused,      // another part's calibration, or one that cannot be bound
};

struct identity_check {
	identity_verdict verdict;
	// refused: why, naming both sides ("calibration is for serial 'A', this part
	// is 'B'"); unverifiable: the warning to show; match: empty.
	std::string reason;

	[[nodiscard]] bool usable() const { return verdict != identity_verdict::refused; }
};

[[nodiscard]] identity_check check_part_identity(const part_identity &calibration,
						 const part_identity &part);

} // namespace tilt
