// SPDX-License-Identifier: MIT
// The per-sample pipeline shared by tiltd, `tiltctl replay` and the benchmarks:
//   calibration → temperature compensation → stationarity-gated averaging →
//   inclination (through the mount matrix) → accuracy.
// Pure and deterministic: no I/O, no clock, no allocation after construction.
// push() is the hot path and does only what must happen per sample (stationarity
// and the sums of the mean); the calibration (affine at a given temperature, so
// it commutes with the mean), trigonometry and the accuracy estimate run on the
// mean in current_reading(). Temperature-dependent coefficients are cached and
// re-evaluated, when a reading is made, if the newest sample's temperature moved by
// more than coefficient_step: the temperature sensor's noise (0.02 °C rms) would
// otherwise re-evaluate them every few samples on the hot path.
//
// The const accessors fill that cache, so one pipeline must not be read from two
// threads at once (it is not written from two either).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tilt/accuracy.hpp"
#include "tilt/averaging.hpp"
#include "tilt/calibration.hpp"
#include "tilt/offset_tracker.hpp"
#include "tilt/physical_range.hpp"
#include "tilt/reading.hpp"
#include "tilt/sample.hpp"
#include "tilt/stationarity.hpp"
#include "tilt/units.hpp"

namespace tilt {

enum class averaging_mode {
	running, // mean of the last n samples, updated every sample
	block,   // mean of consecutive blocks of n samples, updated every n samples
};

// The longest mean the pipeline keeps (its running window is allocated whole):
// 10^5 samples, 100 s at 1 kHz, 2.4 MB.
inline constexpr std::size_t max_average_n = 100000;

struct pipeline_config {
	averaging_mode mode = averaging_mode::running;
	std::size_t average_n = 100; // 1..max_average_n (0 counts as 1)
	stationarity_config stationarity{};
	// Sensor frame → vehicle frame (IIO in_accel_mount_matrix, see mount.hpp).
	matrix3 mount = identity3;
	// Temperature-dependent coefficients are re-evaluated, at a reading, when the
	// temperature moved by more than this since the last evaluation.
	celsius coefficient_step{0.05};
	accuracy_model accuracy{};
	// What the accuracy estimate knows beyond the samples (see accuracy.hpp): the
	// source measures temperature (false: the samples carry a placeholder), and
	// the calibration is verified to be this part's.
	bool temperature_measured = true;
	bool part_identified = true;
	// Samples beyond it are rejected before anything sees them (see
	// physical_range.hpp): one corrupt row must not poison the sums.
	physical_range range{};
};

class pipeline {
public:
	// Throws tilt::error for an average_n beyond max_average_n.
	explicit pipeline(const pipeline_config &cfg = {}, const calibration &cal = {});

	// One sample in. Returns true when a new complete mean is available: every
	// sample once the running window is full, once per block in block mode.
	// A sample beyond config().range is counted in rejected() and otherwise
	// ignored (returns false).
	bool push(const sample &s);

	// The reading of the current mean; before any sample, a default reading with
	// averaged == 0 and valid false. In block mode the last completed block (the partial block
	// before the first one completes).
	// `noise_of_n` (0: the samples in the mean) is the count the Accuracy's noise
	// term assumes: current_reading(max_average_n) is what averaging longer at
	// rest could bring the Accuracy down to (tiltd's Measure).
	[[nodiscard]] reading current_reading(std::size_t noise_of_n = 0) const;

	// Swap the calibration (tiltd commits a new one). The mean restarts: samples
	// corrected by the old calibration never mix with the new ones.
	void set_calibration(const calibration &cal);
	[[nodiscard]] const tilt::calibration &current_calibration() const { return cal_; }
	void set_mount(const matrix3 &mount);
	// Whether the calibration in use is verified to be this part's (accuracy.hpp).
	void set_part_identified(bool identified) { cfg_.part_identified = identified; }
	// The in-service offset correction (offset_tracker.hpp), subtracted from the
	// calibrated mean at the reading's temperature. The mean does not restart:
	// it is applied to the mean, never to the samples.
	void set_offset_correction(const tilt::offset_correction &c);
	[[nodiscard]] const tilt::offset_correction &offset_correction() const { return track_; }

	// Forget all samples (averaging and stationarity state).
	void reset();

	[[nodiscard]] const pipeline_config &config() const { return cfg_; }
	// Samples taken in (rejected ones not included).
	[[nodiscard]] std::uint64_t samples() const { return samples_; }
	// Samples rejected as beyond the physical range since construction or reset().
	[[nodiscard]] std::uint64_t rejected() const { return rejected_; }
	[[nodiscard]] std::uint64_t motion_events() const { return detector_.motion_events(); }
	// The detector's verdict after the newest sample (the stationary periods).
	[[nodiscard]] bool stationary() const { return detector_.stationary(); }
	// Corrected sensor-frame accelerometer of the current mean (g).
	[[nodiscard]] std::array<g_force, 3> mean_accel() const;

private:
	// The calibration at one temperature as an affine map a = m·raw + t, then the
	// linearity term when any axis has one. Means are of raw samples.
	struct coefficients {
		std::array<std::array<double, 3>, 3> m{};
		std::array<double, 3> t{};
		std::array<double, 3> k2{};
		std::array<double, 3> k3{};
		std::array<double, 3> track{}; // the offset correction at this temperature
		bool linear_only = true;
		double temperature = 0.0;
		bool valid = false;
	};
	// The coefficients at the newest sample's temperature (within coefficient_step).
	[[nodiscard]] const coefficients &coefficients_now() const;
	void refresh_coefficients(double t) const;
	[[nodiscard]] std::array<double, 3> correct(const std::array<double, 3> &raw) const;
	void restart_mean();

	pipeline_config cfg_;
	tilt::calibration cal_;
	tilt::offset_correction track_;
	stationarity_detector detector_;
	running_mean<3> window_;
	block_mean<3> block_;
	mutable coefficients coef_;
	// The Accuracy's last bounds, reused while a part at rest barely changes
	// them: one for the readings, one for those with another noise_of_n.
	mutable std::array<accuracy_cache, 2> bound_cache_;
	// Newest sample.
	std::chrono::nanoseconds time_{};
	double temperature_ = 25.0;
	double yaw_rate_ = 0.0;
	unsigned axes_ = 3;
	std::uint64_t samples_ = 0;
	std::uint64_t rejected_ = 0;
};

} // namespace tilt
