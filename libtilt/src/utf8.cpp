// SPDX-License-Identifier: MIT
#include "tilt/utf8.hpp"

#include <cstdio>

namespace tilt {

std::optional<std::size_t> first_invalid_utf8(std::string_view text)
{
	const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
	std::size_t i = 0;
	while (i < text.size()) {
		const unsigned char b = byte(i);
		if (b < 0x80) {
			++i;
			continue;
		}
		std::size_t len = 0;
		unsigned char lo = 0x80, hi = 0xbf; // allowed range of the second byte
		if (b >= 0xc2 && b <= 0xdf) {
			len = 2;
		} else if (b >= 0xe0 && b <= 0xef) {
			len = 3;
			if (b == 0xe0)
				lo = 0xa0; // overlong
			else if (b == 0xed)
				hi = 0x9f; // UTF-16 surrogates
		} else if (b >= 0xf0 && b <= 0xf4) {
			len = 4;
			if (b == 0xf0)
				lo = 0x90; // overlong
			else if (b == 0xf4)
				hi = 0x8f; // above U+10FFFF
		} else {
			return i; // a continuation byte, an overlong 0xc0/0xc1 or 0xf5..0xff
		}
		if (i + len > text.size() || byte(i + 1) < lo || byte(i + 1) > hi)
			return i;
		for (std::size_t k = 2; k < len; ++k)
			if (byte(i + k) < 0x80 || byte(i + k) > 0xbf)
				return i;
		i += len;
	}
	return std::nullopt;
}

std::string utf8_problem(std::string_view text)
{
	const auto at = first_invalid_utf8(text);
	if (!at)
		return {};
	char buf[64];
	std::snprintf(buf, sizeof(buf), "byte %zu is 0x%02x", *at,
		      static_cast<unsigned>(static_cast<unsigned char>(text[*at])));
	return buf;
}

} // namespace tilt
