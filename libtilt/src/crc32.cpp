// SPDX-License-Identifier: MIT
#include "tilt/crc32.hpp"

#include <cstdio>

#include <zlib.h>

namespace tilt {

std::string crc32_hex(std::string_view bytes)
{
	// crc32_z takes a size_t length: no truncation for any size.
	const auto crc = crc32_z(0L, reinterpret_cast<const Bytef *>(bytes.data()), bytes.size());
	char buf[9];
	std::snprintf(buf, sizeof(buf), "%08lx", static_cast<unsigned long>(crc & 0xffffffffUL));
	return buf;
}

} // namespace tilt
