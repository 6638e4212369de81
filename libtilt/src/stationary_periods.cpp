// SPDX-License-Identifier: MIT
#include "tilt/stationary_periods.hpp"

#include <cmath>

namespace tilt {

stationary_period_collector::stationary_period_collector(const stationary_period_config &cfg)
	: cfg_(cfg)
{
	if (cfg_.chunk == 0)
		cfg_.chunk = 1;
}

void stationary_period_collector::reset()
{
	resting_ = false;
	chunk_ = {};
	guard_ = {};
	total_ = {};
	chunks_ = 0;
}

bool stationary_period_collector::close(bool drop_guard)
{
	if (!drop_guard)
		total_.add(guard_);
	const bool done = total_.n >= static_cast<std::uint64_t>(cfg_.min_chunks) * cfg_.chunk &&
			  total_.n > 0;
	if (done) {
		const double n = static_cast<double>(total_.n);
		for (std::size_t i = 0; i < 3; ++i)
			last_.accel[i] = shift_[i] + total_.accel[i] / n;
		last_.temperature = shift_t_ + total_.temperature / n;
		last_.samples = total_.n;
		last_.accel_axes = axes_;
	}
	chunk_ = {};
	guard_ = {};
	total_ = {};
	return done;
}

bool stationary_period_collector::push(const sample &s, bool stationary)
{
	if (!stationary) {
		if (!resting_)
			return false;
		resting_ = false;
		return close(true);
	}
	if (!resting_) {
		resting_ = true;
		for (std::size_t i = 0; i < 3; ++i)
			shift_[i] = s.accel[i].value();
		shift_t_ = s.temperature.value();
		axes_ = s.accel_axes;
		chunk_ = {};
		guard_ = {};
		total_ = {};
		chunks_ = 0;
	}
	for (std::size_t i = 0; i < 3; ++i)
		chunk_.accel[i] += s.accel[i].value() - shift_[i];
	chunk_.temperature += s.temperature.value() - shift_t_;
	if (++chunk_.n < cfg_.chunk)
		return false;

	// A chunk is complete. The first of a stretch is the settling guard; each
	// later one becomes the guard and the previous guard is trusted.
	const double chunk_t = shift_t_ + chunk_.temperature / static_cast<double>(chunk_.n);
	if (++chunks_ == 1) {
		chunk_ = {};
		return false;
	}
	if (guard_.n > 0) {
		if (total_.n == 0)
			start_t_ = shift_t_ + guard_.temperature / static_cast<double>(guard_.n);
		total_.add(guard_);
	}
	guard_ = chunk_;
	chunk_ = {};
	if (total_.n > 0 && std::fabs(chunk_t - start_t_) > cfg_.split_step.value()) {
		// Still at rest, but the temperature moved on: this period ends with the
		// guard (no motion to fear), the next begins with the next chunk.
		return close(false);
	}
	return false;
}

bool stationary_period_collector::flush()
{
	if (!resting_)
		return false;
	resting_ = false;
	return close(true);
}

stationary_period calibrated_period(const calibration &cal, const raw_period &p)
{
	stationary_period out;
	std::array<g_force, 3> raw{g_force(p.accel[0]), g_force(p.accel[1]), g_force(p.accel[2])};
	out.temperature = celsius(p.temperature);
	out.samples = p.samples;
	if (!cal.calibrated()) {
		out.accel = raw;
		return out;
	}
	out.accel = cal.apply(raw, out.temperature);
	return out;
}

} // namespace tilt
