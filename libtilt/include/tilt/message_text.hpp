// SPDX-License-Identifier: MIT
// Outside text inside an error message: quoted, escaped and cut short, so a 1 MB
// field or a control byte of a hostile file never reaches a terminal or a log as is.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace tilt {

// The longest piece of outside text a message quotes, in bytes of the original.
inline constexpr std::size_t quoted_max_bytes = 64;

// The text escaped and cut as quoted_text() does, without the quotes and the length:
// for "key=value" forms.
[[nodiscard]] std::string escaped_text(std::string_view text, std::size_t max_bytes = quoted_max_bytes);

// 'text' in single quotes. Printable ASCII and valid UTF-8 pass; control bytes,
// DEL, bytes that are not valid UTF-8, the quote and the backslash are escaped
// (\n, \t, \r, \', \\, \xNN). Beyond max_bytes the text is cut at a character
// boundary and "…' (N bytes)" says how long it was.
[[nodiscard]] std::string quoted_text(std::string_view text, std::size_t max_bytes = quoted_max_bytes);

} // namespace tilt
