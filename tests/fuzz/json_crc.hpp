// SPDX-License-Identifier: MIT
// For the harnesses of tilt's checksummed JSON files (store_fuzz,
// offset_tracker_store_fuzz): most random text fails the checksum first, so with
// the first input byte odd a harness sets "crc32" right — CRC-32 over the sorted
// dump without it, as the formats say — and the fuzzer reaches the checks behind.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "tilt/crc32.hpp"

inline std::string with_right_crc(const std::string &text)
{
	auto j = nlohmann::json::parse(text, nullptr, false);
	if (j.is_discarded() || !j.is_object())
		return text;
	j.erase("crc32");
	const auto replace = nlohmann::json::error_handler_t::replace;
	j["crc32"] = tilt::crc32_hex(j.dump(-1, ' ', false, replace));
	return j.dump(-1, ' ', false, replace);
}
