// SPDX-License-Identifier: MIT
// The stationary periods of a sample stream, for the offset tracker: the mean raw
// acceleration and temperature of each stretch the pipeline's stationarity
// detector calls at rest. The detector sees motion a few samples late and the
// body still rocks for a moment after it settles, so the stretch is summed in
// chunks and its first and last chunk are dropped: a period never holds a sample
// within one chunk of motion. A period that drifts in temperature by more than
// `split_step` is closed and the next one begins (the offset is a function of the
// temperature). Per sample: a few additions, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tilt/calibration.hpp"
#include "tilt/offset_tracker.hpp"
#include "tilt/sample.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct stationary_period_config {
	std::size_t chunk = 500;     // samples per chunk (0.5 s at 1 kHz)
	std::size_t min_chunks = 4;  // chunks a period keeps at least (after the guards)
	celsius split_step{2.0};
};

// Mean raw (uncalibrated) values of one period.
struct raw_period {
	std::array<double, 3> accel{};
	double temperature = 0.0;
	std::uint64_t samples = 0;
	unsigned accel_axes = 3;
};

class stationary_period_collector {
public:
	explicit stationary_period_collector(const stationary_period_config &cfg = {});

	// One sample and the detector's verdict after it. Returns true when a period
	// was completed; last() holds it.
	bool push(const sample &s, bool stationary);
	// The stream ends (end of a capture, shutdown): the current stretch closes
	// as if motion began, so a stream cut in two while moving yields the same
	// periods as the whole.
	bool flush();
	[[nodiscard]] const raw_period &last() const { return last_; }
	// Forget the stretch in progress (a new calibration).
	void reset();

	[[nodiscard]] const stationary_period_config &config() const { return cfg_; }

private:
	struct sums {
		std::array<double, 3> accel{};
		double temperature = 0.0;
		std::uint64_t n = 0;
		void add(const sums &o)
		{
			for (std::size_t i = 0; i < 3; ++i)
				accel[i] += o.accel[i];
			temperature += o.temperature;
			n += o.n;
		}
	};
	bool close(bool drop_guard);
	void chunk_done();

	stationary_period_config cfg_;
	bool resting_ = false;
	std::array<double, 3> shift_{}; // sums are relative to the first sample
	double shift_t_ = 0.0;
	unsigned axes_ = 3;
	sums chunk_{};       // filling
	sums guard_{};       // the newest complete chunk, not yet trusted
	sums total_{};       // trusted chunks
	std::size_t chunks_ = 0; // complete chunks of this stretch, the first one dropped
	double start_t_ = 0.0;   // mean temperature of the first trusted chunk
	raw_period last_{};
};

// A raw period through the calibration at its mean temperature: what the
// tracker is fed (calibrated, not tracked).
[[nodiscard]] stationary_period calibrated_period(const calibration &cal, const raw_period &p);

} // namespace tilt
