// SPDX-License-Identifier: MIT
// The calibration store loader (tiltd's state file, tiltctl import/inspect): any
// text is either a calibration or refused with store_error and a clean message.
// What is accepted is complete: it is written again and reads back equal.
//
// Most random text fails the checksum first. With the first byte odd, the
// harness sets "crc32" right (zlib over the sorted dump without it, as the format
// says) so the fuzzer also reaches the checks behind the checksum.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "json_crc.hpp"
#include "tilt/error.hpp"
#include "tilt/store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	if (size == 0)
		return 0;
	std::string text(reinterpret_cast<const char *>(data) + 1, size - 1);
	if (data[0] & 1)
		text = with_right_crc(text);

	tilt::calibration cal;
	try {
		cal = tilt::from_json_text(text, {}, "fuzz.json"); // no part check: inspection
	} catch (const tilt::store_error &e) {
		FUZZ_CHECK_MESSAGE(e.what());
		return 0;
	}
	const std::string again = tilt::to_json_text(cal);
	FUZZ_CHECK(tilt::from_json_text(again, {}, "again.json") == cal);
	return 0;
}
