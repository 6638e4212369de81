// SPDX-License-Identifier: MIT
#include "tilt/stationarity.hpp"

#include <cmath>

namespace tilt {

stationarity_detector::stationarity_detector(const stationarity_config &cfg)
	: cfg_(cfg),
	  alpha_(1.0 / static_cast<double>(cfg.window ? cfg.window : 1)),
	  enter_var_(to_g(cfg.max_accel_rms).value() * to_g(cfg.max_accel_rms).value()),
	  leave_var_(enter_var_ * cfg.hysteresis * cfg.hysteresis),
	  enter_rate_(cfg.max_rate.value()),
	  leave_rate_(cfg.max_rate.value() * cfg.hysteresis)
{
}

bool stationarity_detector::push(const sample &s)
{
	if (!primed_) {
		for (std::size_t i = 0; i < 3; ++i)
			mean_[i] = s.accel[i].value();
		primed_ = true;
	}
	// Exponentially weighted mean and variance (West's update): O(1), no buffer,
	// and it reacts within one sample to a jolt of a few times the threshold.
	// Only the sum of the per-axis variances is ever compared, and the update
	// v ← (1 − α)(v + α·d²) is linear in v, so one summed variance is updated
	// instead of three: the same value, a third of the work.
	const double al = alpha_;
	double d2 = 0.0;
#pragma GCC unroll 3
	for (std::size_t i = 0; i < 3; ++i) {
		const double d = s.accel[i].value() - mean_[i];
		mean_[i] += al * d;
		d2 += d * d;
	}
	const double var = (1.0 - al) * (var_ + al * d2);
	var_ = var;
	const double rate = std::fabs(s.yaw_rate.value());
	changed_ = false;
	if (stationary_) {
		if (rate > enter_rate_ || var > enter_var_) {
			stationary_ = false;
			changed_ = true;
			quiet_ = 0;
			++motion_events_;
		}
	} else if (rate < leave_rate_ && var < leave_var_) {
		if (++quiet_ >= cfg_.settle) {
			stationary_ = true;
			changed_ = true;
		}
	} else {
		quiet_ = 0;
	}
	return stationary_;
}

milli_g stationarity_detector::accel_rms() const
{
	return to_mg(g_force(std::sqrt(var_)));
}

void stationarity_detector::reset()
{
	mean_ = {};
	var_ = 0.0;
	primed_ = false;
	stationary_ = true;
	changed_ = false;
	quiet_ = 0;
	motion_events_ = 0;
}

} // namespace tilt
