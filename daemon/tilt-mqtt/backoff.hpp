// SPDX-License-Identifier: MIT
// How long to wait before the next connection attempt: the first delay, then
// twice the last, at most the maximum; a successful connection starts over.
// (libmosquitto's reconnect_delay_set does this only inside its own loops,
// which tilt-mqtt does not run: see mqtt_link.hpp.)
#pragma once

#include <algorithm>
#include <chrono>

namespace tilt_mqtt {

class backoff {
public:
	backoff(std::chrono::seconds first, std::chrono::seconds max)
		: first_(first), max_(std::max(first, max)), next_(first)
	{
	}

	// The wait before the next attempt; the one after it will be longer.
	std::chrono::seconds next()
	{
		const auto d = next_;
		next_ = std::min(max_, next_ * 2);
		return d;
	}

	void reset() { next_ = first_; }

private:
	std::chrono::seconds first_, max_, next_;
};

} // namespace tilt_mqtt
