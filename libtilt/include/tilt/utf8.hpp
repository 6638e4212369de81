// SPDX-License-Identifier: MIT
// Is text valid UTF-8? JSON (the store, D-Bus strings) can carry nothing else, and
// a JSON library's own complaint about a stray byte says little to a user.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tilt {

// The offset of the first byte that does not start a valid UTF-8 sequence
// (overlong forms, surrogates and code points above U+10FFFF are invalid), or
// nullopt when all of `text` is valid.
[[nodiscard]] std::optional<std::size_t> first_invalid_utf8(std::string_view text);

// "byte 3 is 0xff" for messages, or empty when `text` is valid UTF-8.
[[nodiscard]] std::string utf8_problem(std::string_view text);

} // namespace tilt
