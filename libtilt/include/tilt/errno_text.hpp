// SPDX-License-Identifier: MIT
// The text of an errno value for messages, thread-safe (strerror is not).
#pragma once

#include <string>

namespace tilt {

// Accepts errno (EIO) and the negative returns of sd-bus, libiio and the kernel (-EIO).
[[nodiscard]] std::string errno_text(int err);

} // namespace tilt
