// SPDX-License-Identifier: MIT
// The offset tracker's state file (tiltd's state directory): any text is either
// restored or refused with store_error and a clean message, the tracker then
// untouched; a restored state is written again and reads back to the same text.
// As in store_fuzz.cpp, with the first byte odd the harness sets "crc32" right so
// the checks behind the checksum are reached too.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "json_crc.hpp"
#include "tilt/error.hpp"
#include "tilt/offset_tracker.hpp"
#include "tilt/offset_tracker_store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	if (size == 0)
		return 0;
	std::string text(reinterpret_cast<const char *>(data) + 1, size - 1);
	if (data[0] & 1)
		text = with_right_crc(text);
	// The seeds are states of this part under this calibration.
	const tilt::tracker_binding b{"adxc1501", "4711", 3, "89abcdef"};

	tilt::offset_tracker t;
	const std::string before = tilt::tracker_to_json_text(t, b);
	try {
		const auto r = tilt::tracker_from_json_text(text, b, t, "fuzz.json");
		if (r.status != tilt::tracker_load_status::loaded)
			return 0;
	} catch (const tilt::store_error &e) {
		FUZZ_CHECK_MESSAGE(e.what());
		FUZZ_CHECK(tilt::tracker_to_json_text(t, b) == before); // untouched
		return 0;
	}
	const std::string again = tilt::tracker_to_json_text(t, b);
	tilt::offset_tracker t2;
	FUZZ_CHECK(tilt::tracker_from_json_text(again, b, t2, "again.json").status ==
		   tilt::tracker_load_status::loaded);
	FUZZ_CHECK(tilt::tracker_to_json_text(t2, b) == again);
	return 0;
}
