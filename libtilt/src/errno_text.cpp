// SPDX-License-Identifier: MIT
#include "tilt/errno_text.hpp"

#include <cstring>

namespace tilt {

std::string errno_text(int err)
{
	char buf[128];
	// The GNU strerror_r (g++ defines _GNU_SOURCE): returns the text, which may or
	// may not live in buf.
	return ::strerror_r(err < 0 ? -err : err, buf, sizeof(buf));
}

} // namespace tilt
