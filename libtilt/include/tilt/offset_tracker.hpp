// SPDX-License-Identifier: MIT
// In-service offset tracking: the offset that appears after the end-of-line
// calibration (ageing, stress) estimated from the stationary periods of normal use.
//
// While the vehicle is parked a 3-axis part sees gravity alone, so the calibrated
// mean m of a stationary period satisfies |m − o| = 1 g, o being the offset the
// calibration does not know. Across parkings at different slopes and headings
// that constraint makes o observable: a sphere fit of fixed radius 1 g, offset
// only, solved per temperature band by Gauss–Newton with robust weights:
//
//   r_i(o) = |m_i − o| − 1,   u_i = (m_i − o)/|m_i − o|,   J_i = −u_iᵀ
//   δ = (Σ w_i u_i u_iᵀ + λI)⁻¹ (Σ w_i u_i r_i − λo)       (10 iterations, fixed)
//
//   - gate: a period with | |m| − 1 | beyond `gate` (50 mg) is rejected before the
//     fit (a bump or a push during the "stationary" period, a car being towed);
//   - Huber weights with a scale from the median absolute residual, and periods
//     beyond `trim` scales get weight 0 (trimmed): a few bad periods cannot move
//     the estimate;
//   - prior: o ~ 0 with σ₀ = limit / 3. It sets the posterior uncertainty
//     (Σ w u uᵀ / s² + I / σ₀²)⁻¹, s the robust scale; in the solve it pulls
//     only at the scale's floor (λ = min_scale² / σ₀²), enough to keep the
//     system well posed, never enough to fight the data;
//   - observability, per axis: the orientation spread the axis saw (the
//     information of the axis given the other axes, per period, as a
//     sin²-angle) must reach `min_spread` and the posterior σ must be below
//     `max_sigma_ratio` · σ₀. An axis that fails keeps o = 0 and the prior
//     uncertainty (the limit): no correction without evidence. The fit is then
//     redone with that axis held at 0, so it cannot absorb the others' error;
//   - bound: |o| ≤ limit per axis (default 10 mg, the article's uncalibratable
//     offset variation), whatever the data say.
// Everything is a pure function of the periods kept, in order: deterministic, and
// a state restored from a file gives exactly the estimate it was saved with.
//
// Temperature bands: width `band_width` (10 °C) from `band_low` (−40 °C); a
// period counts in the band of its mean temperature (beyond the ends, the end
// band). Each band keeps its newest `max_periods_per_band` periods (older ones
// are dropped, so an offset that keeps ageing is followed). Between the centres
// of two bands whose axis is observable the correction is interpolated linearly;
// beyond the outermost observable band it is held. Its uncertainty grows by
// `extrapolation_growth` per °C of distance from the nearest band centre, up to
// the limit: between two centres too, since the offset may move within a band in
// ways a line does not follow (a band's estimate is what its periods saw there).
//
// A 2-axis part (ADXC1500) has no |a| = 1 constraint: its z is reconstructed from
// x and y assuming |a| = 1, so any x/y offset is consistent with some z. The
// tracker records nothing for it and never corrects: every axis keeps the prior
// uncertainty (see README, "In-service offset tracking").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tilt/units.hpp"

namespace tilt {

// One completed stationary period: the calibrated (not tracked) mean acceleration
// in the sensor frame, its mean temperature and how many samples it holds.
struct stationary_period {
	std::array<g_force, 3> accel{};
	celsius temperature{25.0};
	std::uint64_t samples = 0;
	friend bool operator==(const stationary_period &, const stationary_period &) = default;
};

struct offset_tracker_config {
	milli_g limit{10.0};                 // |correction| per axis never beyond
	milli_g gate{50.0};                  // | |m| − 1 | beyond: the period is rejected
	double huber_k = 1.345;              // Huber threshold, in robust scales
	double trim = 4.0;                   // weight 0 beyond this many robust scales
	milli_g min_scale{0.1};              // floor of the robust scale (noise, quantisation)
	celsius band_low{-40.0};
	celsius band_width{10.0};
	std::size_t bands = 15;              // −40…110 °C with the defaults
	std::size_t max_periods_per_band = 100;
	std::size_t min_periods = 8;         // per band, before any axis is estimated
	double min_spread = 0.0027;          // sin²(3°): orientation spread an axis needs
	double max_sigma_ratio = 0.3;        // posterior σ / prior σ an axis needs
	double extrapolation_growth_mg_per_c = 0.2; // uncertainty (3σ) growth away from the data
	std::uint64_t min_samples = 1000;    // a shorter period is not used
};

// The tracked offset of one axis at one temperature. `uncertainty` is a 3σ
// bound in mg: the limit when the axis is not tracked.
struct axis_offset {
	g_force offset{0.0};
	milli_g uncertainty{0.0};
	bool tracked = false;
	friend bool operator==(const axis_offset &, const axis_offset &) = default;
};

struct band_estimate {
	celsius low{0.0};
	celsius high{0.0};
	std::size_t periods = 0; // kept in the band
	std::size_t used = 0;    // with a non-zero weight in its fit
	std::array<axis_offset, 3> axis{};
};

// What the pipeline applies: the band estimates, evaluated at a temperature.
// A plain value (copied into the pipeline); empty when nothing is tracked.
class offset_correction {
public:
	offset_correction() = default;
	offset_correction(std::vector<band_estimate> bands, milli_g limit, double growth_mg_per_c);

	// Correction to subtract from the calibrated acceleration at temperature t.
	[[nodiscard]] std::array<axis_offset, 3> at(celsius t) const;
	[[nodiscard]] bool empty() const { return bands_.empty(); }
	[[nodiscard]] const std::vector<band_estimate> &bands() const { return bands_; }

private:
	std::vector<band_estimate> bands_;
	milli_g limit_{10.0};
	double growth_ = 0.2;
};

enum class period_verdict {
	kept,       // added to its band
	too_short,  // fewer than min_samples
	gated,      // | |m| − 1 | beyond the gate
	two_axis,   // a 2-axis part: nothing to track
	not_finite, // a NaN or infinity (never kept)
};

[[nodiscard]] const char *verdict_name(period_verdict v);

class offset_tracker {
public:
	// Throws tilt::error for a configuration that cannot work (no band, a
	// non-positive width or limit, accel_axes other than 2 or 3).
	explicit offset_tracker(const offset_tracker_config &cfg = {}, unsigned accel_axes = 3);

	// One completed stationary period. Re-estimates its band when it was kept.
	period_verdict add(const stationary_period &p);

	// The correction the pipeline applies, and its value at one temperature.
	[[nodiscard]] const offset_correction &correction() const { return correction_; }
	[[nodiscard]] std::array<axis_offset, 3> at(celsius t) const { return correction_.at(t); }
	[[nodiscard]] const std::vector<band_estimate> &bands() const { return correction_.bands(); }

	// Periods offered (add() calls), kept in the bands now, and used by the fits.
	[[nodiscard]] std::uint64_t periods_seen() const { return seen_; }
	[[nodiscard]] std::uint64_t periods_rejected() const { return rejected_; }
	[[nodiscard]] std::size_t periods_kept() const;
	[[nodiscard]] std::size_t periods_used() const;

	// The periods kept, band by band, oldest first: what the store persists.
	[[nodiscard]] const std::vector<std::vector<stationary_period>> &periods() const { return kept_; }
	// Rebuild from persisted periods and counters (the store); the estimate is
	// recomputed, so it is the same as before the save.
	void restore(const std::vector<stationary_period> &periods, std::uint64_t seen,
		     std::uint64_t rejected);

	// Forget everything (a new calibration, ResetOffsetTracking).
	void reset();

	[[nodiscard]] const offset_tracker_config &config() const { return cfg_; }
	[[nodiscard]] unsigned accel_axes() const { return axes_; }
	[[nodiscard]] std::size_t band_of(celsius t) const;

private:
	void estimate_band(std::size_t b);
	void rebuild_correction();

	offset_tracker_config cfg_;
	unsigned axes_;
	std::vector<std::vector<stationary_period>> kept_;
	std::vector<band_estimate> estimates_;
	offset_correction correction_;
	std::uint64_t seen_ = 0;
	std::uint64_t rejected_ = 0;
};

} // namespace tilt
