// SPDX-License-Identifier: MIT
// Is the vehicle at rest? Decided per sample from the gyro rate and the spread of
// the accelerometer, with hysteresis so a single quiet sample in the middle of a
// motion never lets the averaging restart on moving data.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct stationarity_config {
	// Motion starts when |yaw rate| exceeds max_rate or the accelerometer's rms
	// spread (root of the summed per-axis variances) exceeds max_accel_rms.
	deg_per_s max_rate{2.0};
	milli_g max_accel_rms{20.0};
	// Length of the exponentially weighted variance window, in samples: the weight
	// of a sample is 1/window. An exponential window costs O(1) and no memory.
	std::size_t window = 32;
	// Rest resumes only after `settle` consecutive samples below
	// hysteresis × both thresholds.
	std::size_t settle = 32;
	double hysteresis = 0.7;
};

class stationarity_detector {
public:
	explicit stationarity_detector(const stationarity_config &cfg = {});

	// Feed one sample; returns stationary() after it.
	bool push(const sample &s);

	// The part starts at rest: the first capture or reading needs no settle time.
	[[nodiscard]] bool stationary() const { return stationary_; }
	// True when the last push() changed the state (rest→motion or motion→rest).
	[[nodiscard]] bool changed() const { return changed_; }
	// Number of rest→motion transitions since construction or reset().
	[[nodiscard]] std::uint64_t motion_events() const { return motion_events_; }
	// rms spread of the accelerometer now (root of the summed variances).
	[[nodiscard]] milli_g accel_rms() const;
	[[nodiscard]] const stationarity_config &config() const { return cfg_; }

	void reset();

private:
	stationarity_config cfg_;
	double alpha_;
	double enter_var_;  // g², threshold to start motion
	double leave_var_;  // g², threshold to end it
	double enter_rate_; // °/s
	double leave_rate_;
	std::array<double, 3> mean_{};
	double var_ = 0.0; // summed over the axes, g²
	bool primed_ = false;
	bool stationary_ = true;
	bool changed_ = false;
	std::size_t quiet_ = 0;
	std::uint64_t motion_events_ = 0;
};

} // namespace tilt
