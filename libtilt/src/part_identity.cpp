// SPDX-License-Identifier: MIT
#include "tilt/part_identity.hpp"

#include <utility>

#include "tilt/calibration.hpp"
#include "tilt/message_text.hpp"

namespace tilt {

part_identity identity_of(const calibration &cal) { return {cal.model, cal.serial}; }

std::string describe(const part_identity &part)
{
	if (part.model.empty() && part.serial.empty())
		return "an unidentified part";
	if (part.model.empty())
		return "a part of unknown model, serial " + quoted_text(part.serial);
	return escaped_text(part.model) +
	       (part.serial.empty() ? " (no serial)" : " serial " + quoted_text(part.serial));
}

identity_check check_part_identity(const part_identity &cal, const part_identity &part)
{
	const auto refused = [](std::string why) {
		return identity_check{identity_verdict::refused, std::move(why)};
	};
	// A model says nothing when unknown on either side; two known ones must agree.
	if (!cal.model.empty() && !part.model.empty() && cal.model != part.model)
		return refused("calibration is for model " + quoted_text(cal.model) +
			       ", this part is " + quoted_text(part.model));
	if (cal.identified()) {
		if (!part.identified())
			return refused("calibration is for serial " + quoted_text(cal.serial) +
				       ", this part has no serial to check it against");
		if (cal.serial != part.serial)
			return refused("calibration is for serial " + quoted_text(cal.serial) +
				       ", this part is " + quoted_text(part.serial));
		return {identity_verdict::match, {}};
	}
	// Made where no serial was known: nothing binds it to this part.
	if (part.identified())
		return refused("calibration was made on an unidentified part (no serial), this part "
			       "is " + quoted_text(part.serial) + ": calibrate this part");
	return {identity_verdict::unverifiable,
		"cannot verify the part: neither it nor the calibration has a serial number"};
}

} // namespace tilt
