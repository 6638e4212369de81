// SPDX-License-Identifier: MIT
#include "tilt/offset_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tilt/error.hpp"

namespace tilt {

namespace {

using vec3 = std::array<double, 3>;
using mat3 = std::array<vec3, 3>;

// Inverse of a symmetric positive definite 3×3 by cofactors; false when it is
// not invertible (a determinant of 0 relative to the matrix's size).
bool invert(const mat3 &a, mat3 &inv)
{
	const double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
	const double c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
	const double c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
	const double det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
	const double size = std::fabs(a[0][0]) + std::fabs(a[1][1]) + std::fabs(a[2][2]);
	if (!(std::fabs(det) > 1e-30 * size * size * size) || !std::isfinite(det))
		return false;
	inv[0][0] = c00 / det;
	inv[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / det;
	inv[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / det;
	inv[1][0] = c01 / det;
	inv[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det;
	inv[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / det;
	inv[2][0] = c02 / det;
	inv[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / det;
	inv[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det;
	return true;
}

double median(std::vector<double> v)
{
	if (v.empty())
		return 0.0;
	std::sort(v.begin(), v.end());
	const std::size_t n = v.size();
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double huber_weight(double r, double scale, double k, double trim)
{
	const double a = std::fabs(r) / scale;
	if (a > trim)
		return 0.0;
	return a <= k ? 1.0 : k / a;
}

struct fit_result {
	vec3 offset{};
	mat3 info{};   // Σ w u uᵀ over the free axes
	double weight = 0.0;
	double scale = 0.0;
	std::size_t used = 0;
};

constexpr int iterations = 10;

// The fixed-radius sphere fit over the free axes (the others held at 0).
fit_result sphere_fit(const std::vector<stationary_period> &ps, const std::array<bool, 3> &free,
		      const offset_tracker_config &cfg, double sigma0)
{
	const double min_scale = to_g(cfg.min_scale).value();
	const std::size_t n = ps.size();
	std::vector<double> r(n), rc(n);
	std::vector<vec3> u(n);
	fit_result f;
	vec3 &o = f.offset;
	for (int it = 0; it <= iterations; ++it) {
		for (std::size_t i = 0; i < n; ++i) {
			vec3 d{};
			double len2 = 0.0;
			for (std::size_t k = 0; k < 3; ++k) {
				d[k] = ps[i].accel[k].value() - o[k];
				len2 += d[k] * d[k];
			}
			const double len = std::sqrt(len2);
			for (std::size_t k = 0; k < 3; ++k)
				u[i][k] = d[k] / len;
			r[i] = len - 1.0;
		}
		// The first pass judges each period against the bulk (residuals about
		// their median: the offset is still in all of them); later passes
		// against the model itself.
		const double centre = it == 0 ? median(r) : 0.0;
		for (std::size_t i = 0; i < n; ++i)
			rc[i] = std::fabs(r[i] - centre);
		const double scale = std::max(min_scale, 1.4826 * median(rc));
		mat3 h{};
		vec3 g{};
		double wsum = 0.0;
		std::size_t used = 0;
		for (std::size_t i = 0; i < n; ++i) {
			const double w = huber_weight(r[i] - centre, scale, cfg.huber_k, cfg.trim);
			if (w == 0.0)
				continue;
			++used;
			wsum += w;
			for (std::size_t a = 0; a < 3; ++a) {
				if (!free[a])
					continue;
				g[a] += w * u[i][a] * r[i];
				for (std::size_t b = 0; b < 3; ++b)
					if (free[b])
						h[a][b] += w * u[i][a] * u[i][b];
			}
		}
		f.info = h;
		f.weight = wsum;
		f.scale = scale;
		f.used = used;
		if (it == iterations)
			break; // the last pass only evaluates weights and information
		// Gauss–Newton with a weak pull to 0, (H + λI)δ = g − λo: the prior
		// o ~ N(0, σ0²) at the floor of the scale. At the residuals' own scale it
		// would fight the data whenever the offset is far from 0 (the residuals
		// are then large because of the offset itself).
		const double lambda = min_scale * min_scale / (sigma0 * sigma0);
		mat3 a = h;
		vec3 rhs{};
		for (std::size_t k = 0; k < 3; ++k) {
			if (free[k]) {
				a[k][k] += lambda;
				rhs[k] = g[k] - lambda * o[k];
			} else {
				a[k] = {0.0, 0.0, 0.0};
				for (auto &row : a)
					row[k] = 0.0;
				a[k][k] = 1.0;
			}
		}
		mat3 inv{};
		if (!invert(a, inv))
			break;
		for (std::size_t k = 0; k < 3; ++k) {
			double dk = 0.0;
			for (std::size_t j = 0; j < 3; ++j)
				dk += inv[k][j] * rhs[j];
			o[k] += free[k] ? dk : 0.0;
		}
	}
	return f;
}

} // namespace

const char *verdict_name(period_verdict v)
{
	switch (v) {
	case period_verdict::kept:
		return "kept";
	case period_verdict::too_short:
		return "too short";
	case period_verdict::gated:
		return "|a| beyond the gate";
	case period_verdict::two_axis:
		return "2-axis part";
	case period_verdict::not_finite:
		return "not finite";
	}
	return "unknown";
}

offset_correction::offset_correction(std::vector<band_estimate> bands, milli_g limit,
				     double growth_mg_per_c)
	: bands_(std::move(bands)), limit_(limit), growth_(growth_mg_per_c)
{
}

std::array<axis_offset, 3> offset_correction::at(celsius t) const
{
	std::array<axis_offset, 3> out{};
	const double tv = t.value();
	for (std::size_t k = 0; k < 3; ++k) {
		out[k] = {g_force(0.0), limit_, false};
		// The tracked bands of this axis around t: the nearest below and above.
		const band_estimate *below = nullptr;
		const band_estimate *above = nullptr;
		for (const auto &b : bands_) {
			if (!b.axis[k].tracked)
				continue;
			const double c = 0.5 * (b.low.value() + b.high.value());
			if (c <= tv)
				below = &b;
			else if (!above)
				above = &b;
		}
		if (!below && !above)
			continue;
		const auto centre = [](const band_estimate *b) {
			return 0.5 * (b->low.value() + b->high.value());
		};
		double off = 0.0, unc = 0.0, gap = 0.0;
		if (below && above) {
			const double ca = centre(below), cb = centre(above);
			const double lam = (tv - ca) / (cb - ca);
			off = (1.0 - lam) * below->axis[k].offset.value() + lam * above->axis[k].offset.value();
			unc = (1.0 - lam) * below->axis[k].uncertainty.value() +
			      lam * above->axis[k].uncertainty.value();
			// A band's estimate holds at its centre; between two centres the
			// offset may move in ways a line does not follow (the part's drift
			// that no parabola follows varies within a band), so the distance
			// to the nearer centre is distance from the data, as beyond the ends.
			gap = std::min(tv - ca, cb - tv);
		} else {
			const band_estimate *b = below ? below : above;
			off = b->axis[k].offset.value();
			unc = b->axis[k].uncertainty.value();
			gap = std::fabs(tv - centre(b));
		}
		unc = std::min(limit_.value(), unc + growth_ * gap);
		out[k] = {g_force(off), milli_g(unc), true};
	}
	return out;
}

offset_tracker::offset_tracker(const offset_tracker_config &cfg, unsigned accel_axes)
	: cfg_(cfg), axes_(accel_axes)
{
	if (accel_axes != 2 && accel_axes != 3)
		throw error("offset tracking: accel_axes is " + std::to_string(accel_axes) +
			    " (must be 2 or 3)");
	if (cfg.bands == 0 || !(cfg.band_width.value() > 0.0) || !(cfg.limit.value() > 0.0) ||
	    !(cfg.gate.value() > 0.0) || cfg.max_periods_per_band == 0 || !(cfg.min_scale.value() > 0.0))
		throw error("offset tracking: the configuration needs at least one band, a positive "
			    "band width, limit, gate, scale floor and periods per band");
	reset();
}

std::size_t offset_tracker::band_of(celsius t) const
{
	const double x = std::floor((t.value() - cfg_.band_low.value()) / cfg_.band_width.value());
	if (!(x > 0.0))
		return 0;
	return std::min(static_cast<std::size_t>(x), cfg_.bands - 1);
}

period_verdict offset_tracker::add(const stationary_period &p)
{
	++seen_;
	auto reject = [this](period_verdict v) {
		++rejected_;
		return v;
	};
	if (axes_ < 3)
		return reject(period_verdict::two_axis);
	double len2 = 0.0;
	for (const auto &a : p.accel)
		len2 += a.value() * a.value();
	if (!std::isfinite(len2) || !std::isfinite(p.temperature.value()))
		return reject(period_verdict::not_finite);
	if (p.samples < cfg_.min_samples)
		return reject(period_verdict::too_short);
	if (std::fabs(std::sqrt(len2) - 1.0) > to_g(cfg_.gate).value())
		return reject(period_verdict::gated);
	const std::size_t b = band_of(p.temperature);
	auto &band = kept_[b];
	band.push_back(p);
	if (band.size() > cfg_.max_periods_per_band)
		band.erase(band.begin(), band.begin() + static_cast<std::ptrdiff_t>(
							   band.size() - cfg_.max_periods_per_band));
	estimate_band(b);
	rebuild_correction();
	return period_verdict::kept;
}

void offset_tracker::estimate_band(std::size_t b)
{
	band_estimate &e = estimates_[b];
	const auto &ps = kept_[b];
	e.periods = ps.size();
	e.used = 0;
	for (auto &a : e.axis)
		a = {g_force(0.0), cfg_.limit, false};
	if (axes_ < 3 || ps.size() < cfg_.min_periods)
		return;

	const double limit = to_g(cfg_.limit).value();
	const double sigma0 = limit / 3.0;
	std::array<bool, 3> free{true, true, true};
	fit_result f;
	mat3 post{};
	// An axis that fails the observability test is held at 0 and the fit redone
	// without it; at most three rounds (one axis dropped per round at least).
	for (int round = 0; round < 4; ++round) {
		f = sphere_fit(ps, free, cfg_, sigma0);
		const double s2 = f.scale * f.scale;
		mat3 a{}, h = f.info;
		for (std::size_t i = 0; i < 3; ++i)
			for (std::size_t j = 0; j < 3; ++j)
				a[i][j] = free[i] && free[j] ? h[i][j] / s2 : 0.0;
		for (std::size_t i = 0; i < 3; ++i)
			a[i][i] += free[i] ? 1.0 / (sigma0 * sigma0) : 1.0;
		if (!invert(a, post))
			post = {};
		// Spread: the information of each axis given the other free axes, per
		// unit of weight — a sin² of the orientation variation it saw.
		mat3 hr = h;
		const double ridge = 1e-12 * std::max(f.weight, 1.0);
		for (std::size_t i = 0; i < 3; ++i) {
			if (!free[i]) {
				hr[i] = {0.0, 0.0, 0.0};
				for (auto &row : hr)
					row[i] = 0.0;
				hr[i][i] = 1.0;
			} else {
				hr[i][i] += ridge;
			}
		}
		mat3 hinv{};
		const bool ok = invert(hr, hinv);
		bool changed = false;
		for (std::size_t i = 0; i < 3; ++i) {
			if (!free[i])
				continue;
			const double spread = ok && f.weight > 0.0 && hinv[i][i] > 0.0
						      ? 1.0 / (hinv[i][i] * f.weight)
						      : 0.0;
			const double sigma = std::sqrt(std::max(post[i][i], 0.0));
			if (spread < cfg_.min_spread || !(sigma <= cfg_.max_sigma_ratio * sigma0)) {
				free[i] = false;
				changed = true;
			}
		}
		if (!changed)
			break;
		if (!free[0] && !free[1] && !free[2])
			return;
	}
	e.used = f.used;
	for (std::size_t i = 0; i < 3; ++i) {
		if (!free[i])
			continue;
		const double sigma = std::sqrt(std::max(post[i][i], 0.0));
		e.axis[i].offset = g_force(std::clamp(f.offset[i], -limit, limit));
		e.axis[i].uncertainty = milli_g(std::min(cfg_.limit.value(), 3.0 * 1000.0 * sigma));
		e.axis[i].tracked = true;
	}
}

void offset_tracker::rebuild_correction()
{
	correction_ = offset_correction(estimates_, cfg_.limit, cfg_.extrapolation_growth_mg_per_c);
}

std::size_t offset_tracker::periods_kept() const
{
	std::size_t n = 0;
	for (const auto &b : kept_)
		n += b.size();
	return n;
}

std::size_t offset_tracker::periods_used() const
{
	std::size_t n = 0;
	for (const auto &e : estimates_)
		n += e.used;
	return n;
}

void offset_tracker::restore(const std::vector<stationary_period> &periods, std::uint64_t seen,
			     std::uint64_t rejected)
{
	reset();
	for (const auto &p : periods) {
		auto &band = kept_[band_of(p.temperature)];
		band.push_back(p);
		if (band.size() > cfg_.max_periods_per_band)
			band.erase(band.begin());
	}
	for (std::size_t b = 0; b < kept_.size(); ++b)
		estimate_band(b);
	rebuild_correction();
	seen_ = seen;
	rejected_ = rejected;
}

void offset_tracker::reset()
{
	kept_.assign(cfg_.bands, {});
	estimates_.assign(cfg_.bands, {});
	for (std::size_t b = 0; b < cfg_.bands; ++b) {
		auto &e = estimates_[b];
		e.low = celsius(cfg_.band_low.value() + static_cast<double>(b) * cfg_.band_width.value());
		e.high = celsius(e.low.value() + cfg_.band_width.value());
		for (auto &a : e.axis)
			a = {g_force(0.0), cfg_.limit, false};
	}
	seen_ = 0;
	rejected_ = 0;
	rebuild_correction();
}

} // namespace tilt
