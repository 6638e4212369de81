// SPDX-License-Identifier: MIT
// At most `hz` messages a second, on a grid of 1/hz as tiltd's PropertiesChanged:
// never two in one period, and a late message does not shift the grid by its
// lateness unless it missed a whole period. Pure (the time is given), so it is
// tested without a clock.
#pragma once

#include <chrono>

namespace tilt_mqtt {

class rate_limit {
public:
	explicit rate_limit(double hz)
		: period_(std::chrono::duration_cast<std::chrono::nanoseconds>(
			  std::chrono::duration<double>(1.0 / hz)))
	{
	}

	// May a message go at `now`? If so its slot is taken.
	bool take(std::chrono::nanoseconds now)
	{
		if (now < next_)
			return false;
		next_ = now - next_ < period_ ? next_ + period_ : now + period_;
		return true;
	}

	// The earliest time take() can succeed.
	[[nodiscard]] std::chrono::nanoseconds next_slot() const { return next_; }
	[[nodiscard]] std::chrono::nanoseconds period() const { return period_; }

private:
	std::chrono::nanoseconds period_;
	std::chrono::nanoseconds next_{};
};

} // namespace tilt_mqtt
