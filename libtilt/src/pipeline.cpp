// SPDX-License-Identifier: MIT
#include "tilt/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tilt/error.hpp"
#include "tilt/inclination.hpp"
#include "tilt/mount.hpp"

namespace tilt {

namespace {
std::size_t checked_average_n(std::size_t n)
{
	if (n > max_average_n)
		throw error("averaging of " + std::to_string(n) + " samples is beyond the " +
			    std::to_string(max_average_n) + " the pipeline keeps");
	return n;
}
} // namespace

pipeline::pipeline(const pipeline_config &cfg, const calibration &cal)
	: cfg_(cfg), cal_(cal), detector_(cfg.stationarity), window_(checked_average_n(cfg.average_n)),
	  block_(cfg.average_n)
{
	cfg_.average_n = window_.capacity();
}

const pipeline::coefficients &pipeline::coefficients_now() const
{
	if (!coef_.valid || std::fabs(temperature_ - coef_.temperature) > cfg_.coefficient_step.value())
		refresh_coefficients(temperature_);
	return coef_;
}

void pipeline::refresh_coefficients(double t) const
{
	// calibration::apply() as an affine map at this temperature: the quadratics
	// and the division by the gain run once per reading at most, never per sample.
	const double dt = t - cal_.reference_temperature.value();
	const unsigned n = std::min(cal_.accel_axes, 3u);
	std::array<double, 3> off{};
	std::array<double, 3> inv_gain{};
	for (unsigned j = 0; j < n; ++j) {
		off[j] = cal_.axis[j].offset(dt);
		inv_gain[j] = 1.0 / cal_.axis[j].gain(dt);
	}
	coefficients &c = coef_;
	for (unsigned i = 0; i < 3; ++i) {
		double ti = 0.0;
		for (unsigned j = 0; j < 3; ++j) {
			c.m[i][j] = i < n && j < n ? cal_.cross_axis[i][j] * inv_gain[j] : 0.0;
			ti -= c.m[i][j] * off[j];
		}
		c.t[i] = ti;
		c.k2[i] = i < n ? cal_.axis[i].k2 : 0.0;
		c.k3[i] = i < n ? cal_.axis[i].k3 : 0.0;
	}
	const auto track = track_.at(celsius(t));
	for (unsigned i = 0; i < 3; ++i)
		c.track[i] = i < n ? track[i].offset.value() : 0.0;
	c.linear_only = std::all_of(c.k2.begin(), c.k2.end(), [](double k) { return k == 0.0; }) &&
			std::all_of(c.k3.begin(), c.k3.end(), [](double k) { return k == 0.0; });
	c.temperature = t;
	c.valid = true;
}

void pipeline::restart_mean()
{
	window_.reset();
	block_.reset();
}

bool pipeline::push(const sample &s)
{
	if (!in_physical_range(s, cfg_.range)) {
		++rejected_;
		return false;
	}
	// Both transitions restart the mean: a resting mean never holds a sample
	// from the motion before it, a moving one none from the rest.
	detector_.push(s);
	if (detector_.changed())
		restart_mean();

	time_ = s.time;
	temperature_ = s.temperature.value();
	yaw_rate_ = s.yaw_rate.value();
	axes_ = s.accel_axes;
	++samples_;
	// The raw vector is averaged; the calibration is applied to the mean (see
	// mean_accel()): at a fixed temperature it is affine, so it commutes with
	// the mean exactly, and the linearity term differs by (k2 + 3·k3·a)·σ², a
	// few 1e-7 g at 4 mg of noise. This keeps push() to the averaging itself.
	const std::array<double, 3> raw{s.accel[0].value(), s.accel[1].value(), s.accel[2].value()};
	if (cfg_.mode == averaging_mode::block)
		return block_.push(raw);
	window_.push(raw);
	return window_.full();
}

std::array<double, 3> pipeline::correct(const std::array<double, 3> &raw) const
{
	const coefficients &c = coefficients_now();
	std::array<double, 3> a;
	for (std::size_t i = 0; i < 3; ++i)
		a[i] = c.m[i][0] * raw[0] + c.m[i][1] * raw[1] + c.m[i][2] * raw[2] + c.t[i];
	if (!c.linear_only)
		for (std::size_t i = 0; i < 3; ++i)
			a[i] -= (c.k2[i] + c.k3[i] * a[i]) * a[i] * a[i];
	for (std::size_t i = 0; i < 3; ++i)
		a[i] -= c.track[i];
	return a;
}

std::array<g_force, 3> pipeline::mean_accel() const
{
	std::array<double, 3> m{};
	if (cfg_.mode == averaging_mode::block)
		m = block_.blocks() ? block_.block() : block_.partial();
	else
		m = window_.mean();
	const auto a = correct(m);
	return {g_force(a[0]), g_force(a[1]), g_force(a[2])};
}

reading pipeline::current_reading(std::size_t noise_of_n) const
{
	reading r;
	if (samples_ == 0)
		return r;
	r.time = time_;
	r.temperature = celsius(temperature_);
	r.yaw_rate = deg_per_s(yaw_rate_);
	r.stationary = detector_.stationary();

	double var = 0.0;
	std::array<milli_g, 3> axis_noise{};
	const unsigned n = std::min(axes_, 3u);
	for (unsigned i = 0; i < n; ++i) {
		double v;
		if (cfg_.mode == averaging_mode::block) {
			const double rms = block_.noise(i).sample_rms;
			v = rms * rms;
		} else {
			v = window_.variance(i);
		}
		// The variance of the raw axis, in corrected units: the gain and
		// cross-axis scale it by the row of the affine map (axes uncorrelated).
		const auto &m = coefficients_now().m;
		double scale = 0.0;
		for (unsigned j = 0; j < n; ++j)
			scale += m[i][j] * m[i][j];
		axis_noise[i] = to_mg(g_force(std::sqrt(v * scale)));
		var = std::max(var, v * scale);
	}
	r.averaged = cfg_.mode == averaging_mode::block
			     ? (block_.blocks() ? block_.size() : block_.filling())
			     : window_.size();
	r.noise_rms = to_mg(g_force(std::sqrt(var)));
	if (r.averaged == 0)
		return r;

	auto a = mean_accel();
	bool saturated = false;
	if (axes_ < 3) {
		// A 2-axis part sits z up: the missing axis is what gravity leaves.
		saturated = a[0].value() * a[0].value() + a[1].value() * a[1].value() >= 1.0;
		a[2] = reconstruct_z(a[0], a[1]);
	}
	const attitude att = tri_axis_attitude(to_vehicle(cfg_.mount, a));
	r.pitch = att.pitch;
	r.roll = att.roll;
	if (saturated || att.saturated) {
		r.accuracy = degrees(90.0);
	} else {
		accuracy_input in;
		in.accel = a;
		in.accel_axes = n;
		in.mount = cfg_.mount;
		in.noise_rms = axis_noise;
		in.averaged = noise_of_n ? noise_of_n : r.averaged;
		in.temperature = cfg_.temperature_measured ? std::optional(r.temperature) : std::nullopt;
		in.part_identified = cfg_.part_identified;
		// A tracked axis: the tracker's σ (its uncertainty is 3σ) replaces the
		// spec's stress and ageing term.
		const auto track = track_.at(r.temperature);
		for (unsigned i = 0; i < n; ++i)
			if (track[i].tracked)
				in.offset_uncertainty[i] = to_g(track[i].uncertainty / 3.0);
		r.accuracy = estimate_accuracy(cal_, in, cfg_.accuracy, &bound_cache_[noise_of_n ? 1 : 0])
				     .accuracy;
	}
	// In-range samples keep every sum finite; this is the last line should a
	// calibration or a future change still produce a NaN.
	r.valid = std::isfinite(r.pitch.value()) && std::isfinite(r.roll.value()) &&
		  std::isfinite(r.accuracy.value());
	return r;
}

void pipeline::set_calibration(const calibration &cal)
{
	cal_ = cal;
	coef_.valid = false;
	restart_mean();
}

void pipeline::set_offset_correction(const tilt::offset_correction &c)
{
	track_ = c;
	coef_.valid = false;
}

void pipeline::set_mount(const matrix3 &mount)
{
	cfg_.mount = mount;
}

void pipeline::reset()
{
	restart_mean();
	detector_.reset();
	coef_.valid = false;
	samples_ = 0;
	rejected_ = 0;
}

} // namespace tilt
