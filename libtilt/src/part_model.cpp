// SPDX-License-Identifier: MIT
#include "tilt/part_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace tilt {

namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

// Register resolutions of the ADXC150x (docs/chip.md §2).
constexpr double accel_lsb_per_g = 16384.0;
constexpr double gyro_lsb_per_dps = 80.0;
constexpr double gyro_range_dps = 300.0;
constexpr double temp_c_per_lsb = 0.004;

// Nonlinearity shapes, both 0 at 0 g and ±1 g (so the ±1 g flip sees the true gain)
// and monotonic in |u| up to 0.5 g, scaled to 1 there: E = u²(1-u²)/0.1875,
// O = u(1-u²)/0.375. Beyond ±1.2 g they are held: the 10 mg part then deviates by
// at most ~34 mg, the datasheet's conservative 30 mg over ±2 g.
constexpr double nl_clip = 1.2;
double shape_even(double u)
{
	u = std::clamp(u, -nl_clip, nl_clip);
	return u * u * (1.0 - u * u) / 0.1875;
}
double shape_odd(double u)
{
	u = std::clamp(u, -nl_clip, nl_clip);
	return u * (1.0 - u * u) / 0.375;
}

// Largest |β·x + α·x²| over [x0, x1].
double parabola_extreme(double alpha, double beta, double x0, double x1)
{
	auto p = [&](double x) { return std::abs((alpha * x + beta) * x); };
	double m = std::max(p(x0), p(x1));
	if (alpha != 0.0) {
		const double xv = -beta / (2.0 * alpha);
		if (xv > x0 && xv < x1)
			m = std::max(m, p(xv));
	}
	return m;
}

// splitmix64: spreads neighbouring seeds (1, 2, 3 ...) over the whole state, so
// parts drawn from consecutive seeds are unrelated.
std::uint64_t mix_seed(std::uint64_t x)
{
	x += 0x9e3779b97f4a7c15ull;
	x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
	x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
	return x ^ (x >> 31);
}

double quantize_to(double v, double lsb_per_unit, double lo, double hi)
{
	return std::clamp(std::nearbyint(v * lsb_per_unit), lo, hi) / lsb_per_unit;
}

} // namespace

double noise_generator::uniform()
{
	// The top 53 bits: every double in [0, 1) with spacing 2^-53.
	return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double noise_generator::gaussian()
{
	if (has_spare_) {
		has_spare_ = false;
		return spare_;
	}
	// Marsaglia's polar form of Box–Muller: the same pair of independent normals
	// without sin/cos, which cost more than the rest of a simulated sample.
	double x = 0.0, y = 0.0, r2 = 0.0;
	do {
		x = 2.0 * uniform() - 1.0;
		y = 2.0 * uniform() - 1.0;
		r2 = x * x + y * y;
	} while (r2 >= 1.0 || r2 == 0.0);
	const double k = std::sqrt(-2.0 * std::log(r2) / r2);
	spare_ = y * k;
	has_spare_ = true;
	return x * k;
}

double noise_generator::bounded(double limit)
{
	if (limit == 0.0)
		return 0.0;
	// 0.27 % of draws fall outside 3σ; redrawing them keeps the distribution's shape.
	for (;;) {
		const double x = gaussian() * limit / 3.0;
		if (std::abs(x) <= std::abs(limit))
			return x;
	}
}

error_model error_model::ideal()
{
	error_model m;
	m.sensitivity = 0.0;
	m.initial_offset = milli_g(0.0);
	m.nonlinearity = milli_g(0.0);
	m.offset_variation = milli_g(0.0);
	m.noise_rms = milli_g(0.0);
	m.cross_axis = 0.0;
	m.gyro_bias = deg_per_s(0.0);
	m.gyro_sensitivity = 0.0;
	m.gyro_noise_rms = deg_per_s(0.0);
	m.temperature_offset = celsius(0.0);
	m.temperature_noise_rms = celsius(0.0);
	m.quantize = false;
	return m;
}

part draw_part(const error_model &m, std::uint64_t seed, unsigned accel_axes)
{
	part p;
	p.accel_axes = accel_axes == 2 ? 2 : 3;
	p.model = p.accel_axes == 2 ? "adxc1500" : "adxc1501";
	char serial[24];
	std::snprintf(serial, sizeof(serial), "sim-%016llx", static_cast<unsigned long long>(seed));
	p.serial = serial;

	noise_generator rng(mix_seed(seed));
	const double dt_lo = error_model::t_min.value() - error_model::t_ref.value();
	const double dt_hi = error_model::t_max.value() - error_model::t_ref.value();
	const double dt_scale = std::max(-dt_lo, dt_hi);
	// All three axes are drawn for either part, so the x and y axes of an ADXC1500
	// and of an ADXC1501 from the same seed are the same.
	for (auto &ax : p.axis) {
		ax.gain = 1.0 + rng.bounded(m.sensitivity);
		ax.offset = to_g(milli_g(rng.bounded(m.initial_offset.value()))).value();
		ax.variation = std::abs(to_g(milli_g(rng.bounded(m.offset_variation.value()))).value());

		// The rotated parabola: a curvature that dominates (the article's "typically
		// a second-order curve") plus a linear rotation, scaled so its extreme
		// deviation over the specified range is the temperature share.
		const double alpha = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(0.5, 1.0);
		const double beta = rng.uniform(-1.0, 1.0);
		const double extreme = parabola_extreme(alpha, beta, dt_lo / dt_scale, dt_hi / dt_scale);
		const double k = m.temperature_share * ax.variation / extreme;
		ax.temperature = quadratic{k * alpha / (dt_scale * dt_scale), k * beta / dt_scale, 0.0};

		// The remaining share as a few slow sinusoids: smooth, bounded, and no
		// quadratic fits them, like stress and hysteresis. Each term is 0 at 25 °C,
		// age 0 and moves by at most 2·w, so the sum stays within the share.
		std::array<double, part_axis_errors::drift_terms> w{};
		double wsum = 0.0;
		for (auto &wk : w) {
			wk = rng.uniform(0.2, 1.0);
			wsum += wk;
		}
		const double drift_limit = (1.0 - m.temperature_share) * ax.variation;
		for (std::size_t k2 = 0; k2 < part_axis_errors::drift_terms; ++k2) {
			ax.drift_weight[k2] = drift_limit / 2.0 * w[k2] / wsum;
			ax.drift_omega[k2] = two_pi / rng.uniform(40.0, 150.0);
			ax.drift_phase[k2] = rng.uniform(0.0, two_pi);
			ax.drift_ageing[k2] = rng.uniform(-1.0, 1.0);
		}

		const double nl = std::abs(to_g(milli_g(rng.bounded(m.nonlinearity.value()))).value());
		const double mix = rng.uniform();
		ax.nl_even = (rng.uniform() < 0.5 ? -1.0 : 1.0) * nl * mix;
		ax.nl_odd = (rng.uniform() < 0.5 ? -1.0 : 1.0) * nl * (1.0 - mix);
	}
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j)
			p.cross_axis[i][j] = i == j ? 1.0 : rng.bounded(m.cross_axis);

	p.gyro_gain = 1.0 + rng.bounded(m.gyro_sensitivity);
	p.gyro_bias = deg_per_s(rng.bounded(m.gyro_bias.value()));
	p.temperature_offset = celsius(rng.bounded(m.temperature_offset.value()));
	p.noise_rms = m.noise_rms;
	p.gyro_noise_rms = m.gyro_noise_rms;
	p.temperature_noise_rms = m.temperature_noise_rms;
	p.ageing_time = m.ageing_time;
	p.quantize = m.quantize;
	return p;
}

part make_corner_part(const error_model &m, const std::array<int, 3> &sign, unsigned accel_axes)
{
	part p;
	p.accel_axes = accel_axes == 2 ? 2 : 3;
	p.model = p.accel_axes == 2 ? "adxc1500" : "adxc1501";
	p.serial = "sim-corner";
	for (const int si : sign)
		p.serial += si > 0 ? "+" : (si < 0 ? "-" : "0");
	const double dt_max = error_model::t_max.value() - error_model::t_ref.value();
	for (std::size_t i = 0; i < 3; ++i) {
		const double sg = sign[i] > 0 ? 1.0 : (sign[i] < 0 ? -1.0 : 0.0);
		auto &ax = p.axis[i];
		const double variation = to_g(m.offset_variation).value();
		ax.gain = 1.0 + sg * m.sensitivity;
		ax.offset = sg * to_g(m.initial_offset).value();
		ax.variation = sg != 0.0 ? variation : 0.0;
		// |dT| is largest at t_max (80 °C against 65 °C at t_min): a pure
		// curvature peaks there.
		ax.temperature = quadratic{sg * m.temperature_share * variation / (dt_max * dt_max), 0.0, 0.0};
		// One term, w·(sin(−π/2 + π·age/ageing_time) + 1) = w·(1 − cos(π·age/T)):
		// 0 when new, 2w at the end of the ageing time, flat in temperature.
		ax.drift_weight = {sg * (1.0 - m.temperature_share) * variation / 2.0, 0.0, 0.0};
		ax.drift_omega = {};
		ax.drift_phase = {-std::numbers::pi / 2.0, 0.0, 0.0};
		ax.drift_ageing = {std::numbers::pi, 0.0, 0.0};
		ax.nl_even = sg * to_g(m.nonlinearity).value();
		ax.nl_odd = 0.0;
	}
	p.cross_axis = identity3;
	p.gyro_gain = 1.0;
	p.gyro_bias = deg_per_s(0.0);
	p.temperature_offset = celsius(0.0);
	p.noise_rms = milli_g(0.0);
	p.gyro_noise_rms = deg_per_s(0.0);
	p.temperature_noise_rms = celsius(0.0);
	p.ageing_time = m.ageing_time;
	p.quantize = m.quantize;
	return p;
}

g_force part::temperature_offset_of(std::size_t i, celsius temperature) const
{
	return g_force(axis[i].temperature(temperature.value() - error_model::t_ref.value()));
}

g_force part::drift(std::size_t i, celsius temperature, std::chrono::nanoseconds age) const
{
	const auto &ax = axis[i];
	const double dt = temperature.value() - error_model::t_ref.value();
	const double aged = ageing_time.count() > 0
				    ? static_cast<double>(age.count()) /
					      static_cast<double>(ageing_time.count())
				    : 0.0;
	double d = 0.0;
	for (std::size_t k = 0; k < part_axis_errors::drift_terms; ++k)
		d += ax.drift_weight[k] *
		     (std::sin(ax.drift_omega[k] * dt + ax.drift_phase[k] + ax.drift_ageing[k] * aged) -
		      std::sin(ax.drift_phase[k]));
	return g_force(d);
}

g_force part::offset(std::size_t i, celsius temperature, std::chrono::nanoseconds age) const
{
	return g_force(axis[i].offset) + temperature_offset_of(i, temperature) +
	       drift(i, temperature, age);
}

g_force part::nonlinearity(std::size_t i, g_force u) const
{
	return g_force(axis[i].nl_even * shape_even(u.value()) + axis[i].nl_odd * shape_odd(u.value()));
}

namespace {
double input_of(const matrix3 &cross, std::size_t i, const std::array<g_force, 3> &a)
{
	double u = 0.0;
	for (std::size_t j = 0; j < 3; ++j)
		u += cross[i][j] * a[j].value();
	return u;
}
} // namespace

g_force part::expected(std::size_t i, const std::array<g_force, 3> &a, celsius temperature,
		       std::chrono::nanoseconds age) const
{
	const double u = input_of(cross_axis, i, a);
	return offset(i, temperature, age) + g_force(axis[i].gain * u) + nonlinearity(i, g_force(u));
}

void part::set_sample_rate(double hz)
{
	noise_scale_ = hz > 0.0 ? std::sqrt(hz / 1000.0) : 1.0;
}

sample part::measure(const std::array<g_force, 3> &true_accel, celsius temperature,
		     std::chrono::nanoseconds time, noise_generator &rng, deg_per_s true_yaw_rate) const
{
	std::array<g_force, 3> offsets{};
	for (std::size_t i = 0; i < accel_axes; ++i)
		offsets[i] = offset(i, temperature, time);
	return measure(true_accel, offsets, temperature, time, rng, true_yaw_rate);
}

sample part::measure(const std::array<g_force, 3> &true_accel, const std::array<g_force, 3> &offsets,
		     celsius temperature, std::chrono::nanoseconds time, noise_generator &rng,
		     deg_per_s true_yaw_rate) const
{
	sample s;
	s.time = time;
	s.accel_axes = accel_axes;
	const double accel_noise = to_g(noise_rms).value() * noise_scale_;
	for (std::size_t i = 0; i < accel_axes; ++i) {
		const double u = input_of(cross_axis, i, true_accel);
		double v = offsets[i].value() + axis[i].gain * u + nonlinearity(i, g_force(u)).value() +
			   accel_noise * rng.gaussian();
		if (quantize)
			v = quantize_to(v, accel_lsb_per_g, -32768.0, 32767.0);
		s.accel[i] = g_force(v);
	}

	double w = gyro_gain * true_yaw_rate.value() + gyro_bias.value() +
		   gyro_noise_rms.value() * noise_scale_ * rng.gaussian();
	if (quantize)
		w = quantize_to(w, gyro_lsb_per_dps, -gyro_range_dps * gyro_lsb_per_dps,
				gyro_range_dps * gyro_lsb_per_dps);
	s.yaw_rate = deg_per_s(w);

	double t = temperature.value() + temperature_offset.value() +
		   temperature_noise_rms.value() * rng.gaussian();
	if (quantize)
		t = error_model::t_ref.value() +
		    quantize_to(t - error_model::t_ref.value(), 1.0 / temp_c_per_lsb, -32768.0, 32767.0);
	s.temperature = celsius(t);
	return s;
}

} // namespace tilt
