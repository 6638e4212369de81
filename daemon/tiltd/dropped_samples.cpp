// SPDX-License-Identifier: MIT
#include "dropped_samples.hpp"

#include <cmath>

namespace tiltd {

void dropped_samples::restart(double rate_hz)
{
	period_ns_ = rate_hz > 0.0 && std::isfinite(rate_hz) ? 1e9 / rate_hz : 0.0;
	last_.reset();
	count_ = 0;
}

void dropped_samples::push(std::chrono::nanoseconds sample_time)
{
	const auto last = last_;
	last_ = sample_time;
	if (!last || period_ns_ <= 0.0)
		return;
	const double gap = static_cast<double>((sample_time - *last).count());
	// A sample's stamp may sit anywhere up to the next DRDY (the driver's
	// rule), so a gap counts only beyond 1.5 periods, rounded to whole ones.
	if (gap > 1.5 * period_ns_)
		count_ += static_cast<std::uint64_t>(std::llround(gap / period_ns_)) - 1;
}

} // namespace tiltd
