// SPDX-License-Identifier: MIT
// What tiltd.conf and tilt-mqtt.conf share: the INI dialect (inih's run-time
// options, set once for both files) and the readers of a value's text.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tilt_config {

// How a parse treats a problem line: tiltd warns and goes on (a typo must not
// stop the daemon), tilt-mqtt stops at the first (inih answers with its line).
enum class on_problem { continue_parse, stop };

// The dialect: [section], key = value (or key: value), full-line comments with #
// or ;, an inline comment after whitespace and ;, a UTF-8 byte order mark; no
// continuation lines (an indented key is a key); a line that is neither form is
// handed to the handler (value NULL) so it can be named; lines up to max_line
// bytes (a heap buffer that grows). Debian's libinih makes these run-time
// variables, and its handler gets no line number (INI_HANDLER_LINENO 0).
void set_inih_dialect(on_problem mode, std::size_t max_line);

// A finite number, the whole text (no trailing characters).
std::optional<double> parse_double(const std::string &s);
// Decimal digits only: no sign, no space (strtoul would wrap "-1").
std::optional<unsigned long> parse_unsigned(const std::string &s);
// A number as a message quotes it (the shortest of ostream's default form).
std::string number(double v);

// A file's table of keys: each Key has `const char *section, *name`.
// The entry for [section] name, or nullptr.
template <typename Key>
const Key *find_key(const std::vector<Key> &table, std::string_view section,
		    std::string_view name)
{
	for (const auto &k : table)
		if (section == k.section && name == k.name)
			return &k;
	return nullptr;
}

// Whether any key of the table lives in [section].
template <typename Key>
bool known_section(const std::vector<Key> &table, std::string_view section)
{
	for (const auto &k : table)
		if (section == k.section)
			return true;
	return false;
}

} // namespace tilt_config
