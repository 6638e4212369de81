// SPDX-License-Identifier: MIT
// A broken invariant in a harness: say which and abort, which libFuzzer reports
// as a crash and saves the input.
#pragma once

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                                       \
	do {                                                                                   \
		if (!(cond)) {                                                                 \
			std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond); \
			std::abort();                                                          \
		}                                                                              \
	} while (0)

#include <string_view>

// An error message built from outside text is fit for a terminal and a log: no
// control byte or DEL (outside text is quoted with tilt::quoted_text, which
// escapes them) and not echoing a huge field (quoted text is cut at 64 bytes).
inline bool message_is_safe(std::string_view m)
{
	if (m.empty() || m.size() > 2048)
		return false;
	for (const unsigned char c : m)
		if (c < 0x20 || c == 0x7f)
			return false;
	return true;
}

// FUZZ_CHECK(message_is_safe(m)), saying which message (escaped) broke it.
#define FUZZ_CHECK_MESSAGE(m)                                                              \
	do {                                                                               \
		const std::string_view fuzz_m_ = (m);                                      \
		if (!message_is_safe(fuzz_m_)) {                                           \
			std::fprintf(stderr, "%s:%d: unsafe message (%zu bytes): ", __FILE__, __LINE__, \
				     fuzz_m_.size());                                      \
			for (const unsigned char c : fuzz_m_.substr(0, 300))               \
				std::fprintf(stderr, c < 0x20 || c >= 0x7f ? "\\x%02x" : "%c", c); \
			std::fprintf(stderr, "\n");                                        \
			std::abort();                                                      \
		}                                                                          \
	} while (0)
