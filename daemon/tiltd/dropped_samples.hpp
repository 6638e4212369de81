// SPDX-License-Identifier: MIT
// SamplesDropped: the samples missing from the sensor's stream, told by the
// samples' own timestamps. A full kernel buffer (tiltd not reading in time), a
// lost burst or a driver that skips DRDYs leaves a gap of whole sample periods
// between two consecutive samples; a source without timestamps (all 0) or
// without a rate counts nothing. Pure, so it is tested without a backend.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace tiltd {

class dropped_samples {
public:
	// A new stream (open, reconnect) at `rate_hz`: counting starts again at 0;
	// the outage before it is no drop (SensorState showed it).
	void restart(double rate_hz);
	// The sensor stopped delivering while tiltd kept asking (a stall, shown
	// as SensorState fault): the gap up to its next sample is no drop.
	void stalled() { last_.reset(); }
	// One sample, in the order the backend delivered them.
	void push(std::chrono::nanoseconds sample_time);
	// Samples missing since the stream started.
	[[nodiscard]] std::uint64_t count() const { return count_; }

private:
	double period_ns_ = 0.0;
	std::optional<std::chrono::nanoseconds> last_;
	std::uint64_t count_ = 0;
};

} // namespace tiltd
