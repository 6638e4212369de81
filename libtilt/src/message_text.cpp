// SPDX-License-Identifier: MIT
#include "tilt/message_text.hpp"

#include <cstdio>

namespace tilt {

namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t utf8_length(std::string_view s, std::size_t i)
{
	const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
	const unsigned c = b(i);
	std::size_t n = 0;
	unsigned lo = 0x80;
	unsigned hi = 0xbf;
	if (c >= 0xc2 && c <= 0xdf) {
		n = 2;
	} else if (c >= 0xe0 && c <= 0xef) {
		n = 3;
		if (c == 0xe0)
			lo = 0xa0;
		else if (c == 0xed)
			hi = 0x9f;
	} else if (c >= 0xf0 && c <= 0xf4) {
		n = 4;
		if (c == 0xf0)
			lo = 0x90;
		else if (c == 0xf4)
			hi = 0x8f;
	} else {
		return 0;
	}
	if (i + n > s.size())
		return 0;
	if (b(i + 1) < lo || b(i + 1) > hi)
		return 0;
	for (std::size_t k = 2; k < n; ++k)
		if (b(i + k) < 0x80 || b(i + k) > 0xbf)
			return 0;
	return n;
}

// Escapes into out; returns how many bytes of text were taken.
std::size_t escape_into(std::string &out, std::string_view text, std::size_t max_bytes)
{
	std::size_t i = 0;
	while (i < text.size() && i < max_bytes) {
		const auto c = static_cast<unsigned char>(text[i]);
		if (c >= 0x80) {
			const std::size_t n = utf8_length(text, i);
			if (n > 0) {
				if (i + n > max_bytes)
					break;
				out.append(text.substr(i, n));
				i += n;
				continue;
			}
		}
		switch (c) {
		case '\n':
			out += "\\n";
			break;
		case '\t':
			out += "\\t";
			break;
		case '\r':
			out += "\\r";
			break;
		case '\'':
			out += "\\'";
			break;
		case '\\':
			out += "\\\\";
			break;
		default:
			if (c < 0x20 || c >= 0x7f) {
				char buf[8];
				std::snprintf(buf, sizeof buf, "\\x%02x", c);
				out += buf;
			} else {
				out += static_cast<char>(c);
			}
		}
		++i;
	}
	return i;
}

} // namespace

std::string escaped_text(std::string_view text, std::size_t max_bytes)
{
	std::string out;
	if (escape_into(out, text, max_bytes) < text.size())
		out += "…";
	return out;
}

std::string quoted_text(std::string_view text, std::size_t max_bytes)
{
	std::string out = "'";
	if (escape_into(out, text, max_bytes) < text.size())
		return out + "…' (" + std::to_string(text.size()) + " bytes)";
	return out + "'";
}

} // namespace tilt
