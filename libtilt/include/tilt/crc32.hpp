// SPDX-License-Identifier: MIT
// The checksum of tilt's JSON files (store.hpp, offset_tracker_store.hpp):
// zlib's CRC-32 of the given bytes as 8 lower-case hex digits. Each format says
// which bytes it covers (the canonical dump of the object without "crc32").
#pragma once

#include <string>
#include <string_view>

namespace tilt {

[[nodiscard]] std::string crc32_hex(std::string_view bytes);

} // namespace tilt
