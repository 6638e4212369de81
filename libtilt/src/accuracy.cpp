// SPDX-License-Identifier: MIT
#include "tilt/accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "tilt/coverage_bound.hpp"

namespace tilt {

namespace {

const double sqrt3 = std::sqrt(3.0);

double asin_clamped(double v)
{
	return std::asin(std::clamp(v, -1.0, 1.0));
}

// The uniform terms of one axis: each half-width L (mg) kept for the
// distribution's quantile, and its standard uncertainty L/√3 returned. A term a
// distrusted calibration claims to remove is two parts' errors, its correction's
// and this part's: two independent terms of the same limit.
struct uniform_terms {
	accuracy_terms &t;
	double var = 0.0;
	milli_g add(double half_width, unsigned copies = 1)
	{
		// Zero widths too: the same terms keep the same places from one
		// reading to the next (coverage_bound_cache compares them in order).
		const double h = std::fabs(half_width);
		for (unsigned c = 0; c < copies && t.limit_count < t.limits.size(); ++c) {
			t.limits[t.limit_count++] = milli_g(h);
			t.uniform_limit = milli_g(t.uniform_limit.value() + h);
			var += h * h / 3.0;
		}
		return milli_g(h * std::sqrt(static_cast<double>(copies)) / sqrt3);
	}
};

// ∂(pitch, roll)/∂a_j (rad/g) at the corrected sensor-frame vector a. False where
// the angles are not differentiable (free fall, pitch ±90°, a 2-axis z of 0).
bool angle_jacobian(const accuracy_input &in, std::array<double, 3> &dpitch,
		    std::array<double, 3> &droll)
{
	const auto &m = in.mount;
	std::array<double, 3> v{};
	for (std::size_t k = 0; k < 3; ++k)
		for (std::size_t j = 0; j < 3; ++j)
			v[k] += m[k][j] * in.accel[j].value();
	const double q = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
	const double rho2 = v[1] * v[1] + v[2] * v[2];
	if (q < 1e-6 || rho2 < 1e-12)
		return false;
	const double rho = std::sqrt(rho2);
	// pitch = atan2(vx, ρ), roll = atan2(vy, vz), ρ = √(vy² + vz²).
	const std::array<double, 3> dp_dv{rho / q, -v[0] * v[1] / (rho * q), -v[0] * v[2] / (rho * q)};
	const std::array<double, 3> dr_dv{0.0, v[2] / rho2, -v[1] / rho2};
	for (std::size_t j = 0; j < 3; ++j) {
		dpitch[j] = 0.0;
		droll[j] = 0.0;
		for (std::size_t k = 0; k < 3; ++k) {
			dpitch[j] += dp_dv[k] * m[k][j];
			droll[j] += dr_dv[k] * m[k][j];
		}
	}
	if (in.accel_axes < 3) {
		// z = √(1 − x² − y²) moves with x and y: ∂z/∂x = −x/z.
		const double z = in.accel[2].value();
		if (z < 1e-6)
			return false;
		for (std::size_t j = 0; j < 2; ++j) {
			const double dz = -in.accel[j].value() / z;
			dpitch[j] += dpitch[2] * dz;
			droll[j] += droll[2] * dz;
		}
		dpitch[2] = 0.0;
		droll[2] = 0.0;
	}
	return true;
}

} // namespace

double temperature_drift_fraction(const calibration &cal, std::optional<celsius> t,
				  const accuracy_model &model)
{
	if (!t)
		return 1.0;
	const double span = model.drift_distance.value() > 0.0 ? model.drift_distance.value() : 1.0;
	const double tv = t->value();
	// Uncalibrated: the datasheet specifies the initial offset at its reference.
	// Calibrated without any temperature point: the calibration's temperature was
	// never measured, so the distance from it is unknown.
	if (!cal.calibrated())
		return std::min(1.0, std::fabs(tv - model.spec_reference.value()) / span);
	// No copy of the points: this runs with every reading (10 Hz in tiltd).
	const std::vector<celsius> &points = cal.temperature_points;
	if (points.empty())
		return 1.0;
	double lo = points[0].value();
	double hi = lo;
	double nearest = std::fabs(tv - lo);
	for (const auto &p : points) {
		lo = std::min(lo, p.value());
		hi = std::max(hi, p.value());
		nearest = std::min(nearest, std::fabs(tv - p.value()));
	}
	if (!(cal.steps & step_temp_offset) || points.size() < 2)
		return std::min(1.0, nearest / span);
	const double outside = tv < lo ? lo - tv : (tv > hi ? tv - hi : 0.0);
	double f = std::min(1.0, outside / span);
	if (points.size() == 2)
		f = std::max(model.two_point_fraction, f);
	return f;
}

std::array<accuracy_terms, 3> accuracy_terms_of(const calibration &cal, const accuracy_input &in,
						const accuracy_model &model)
{
	// An unverified calibration is booked as none, each removed term with the
	// variance of the difference of two parts (see the header).
	const bool trusted = in.part_identified || !cal.calibrated();
	const calibration none{};
	const calibration &c = trusted ? cal : none;
	const bool gain = (c.steps & (step_flip | step_six_position)) != 0;
	const bool offset = (c.steps & (step_zero | step_flip | step_six_position)) != 0;
	const bool linear = (c.steps & step_linearity) != 0;
	const bool cross = (c.steps & step_six_position) != 0;
	// Twice the terms the distrusted calibration claims to remove: its
	// correction and this part's error are two parts' values. A term it leaves
	// alone is this part's own error only.
	const auto copies_if = [&](std::uint32_t steps) {
		return !trusted && (cal.steps & steps) ? 2u : 1u;
	};
	const unsigned w_gain = copies_if(step_flip | step_six_position);
	const unsigned w_offset = copies_if(step_zero | step_flip | step_six_position);
	const unsigned w_linear = copies_if(step_linearity);
	const unsigned w_cross = copies_if(step_six_position);
	const unsigned w_drift = copies_if(step_temp_offset);

	const double share = std::clamp(model.temperature_share, 0.0, 1.0);
	const double variation = model.offset_variation.value();
	const double f = temperature_drift_fraction(c, in.temperature, model);
	const std::size_t n = in.averaged ? in.averaged : 1;

	std::array<accuracy_terms, 3> out{};
	const unsigned axes = std::min(in.accel_axes, 3u);
	for (unsigned i = 0; i < axes; ++i) {
		accuracy_terms &t = out[i];
		uniform_terms u{t};
		const double ai = std::fabs(in.accel[i].value());
		t.sensitivity = u.add(gain ? 0.0 : model.sensitivity * 1000.0 * ai, w_gain);
		t.initial_offset = u.add(offset ? 0.0 : model.initial_offset.value(), w_offset);
		t.nonlinearity = u.add(linear ? 0.0 : model.nonlinearity.value(), w_linear);
		double cross_var = 0.0;
		if (!cross)
			for (unsigned j = 0; j < 3; ++j)
				if (j != i) {
					const double s = u.add(model.cross_axis * 1000.0 *
								       std::fabs(in.accel[j].value()),
							       w_cross)
								 .value();
					cross_var += s * s;
				}
		t.cross_axis = milli_g(std::sqrt(cross_var));
		t.temperature_drift = u.add(share * variation * f, w_drift);

		double gauss = 0.0;
		if (in.offset_uncertainty[i]) {
			t.other_offset = to_mg(g_force(std::fabs(in.offset_uncertainty[i]->value())));
			gauss += t.other_offset.value() * t.other_offset.value();
		} else {
			t.other_offset = u.add((1.0 - share) * variation);
		}
		t.fit_residual = c.calibrated() ? c.residual_near(i, in.accel[i]) : milli_g(0.0);
		gauss += t.fit_residual.value() * t.fit_residual.value();

		double sigma = in.noise_rms[i].value();
		if (n < model.min_noise_samples)
			sigma = std::max(sigma, model.noise_rms.value());
		t.noise = milli_g(sigma / std::sqrt(static_cast<double>(n)));
		gauss += t.noise.value() * t.noise.value();

		t.gaussian = milli_g(std::sqrt(gauss));
		t.combined = milli_g(std::sqrt(u.var + gauss));
	}
	return out;
}

accuracy_estimate estimate_accuracy(const calibration &cal, const accuracy_input &in,
				    const accuracy_model &model, accuracy_cache *cache)
{
	accuracy_estimate r;
	r.axis = accuracy_terms_of(cal, in, model);
	r.coverage = model.coverage;
	std::array<double, 3> dp{}, dr{};
	if (!angle_jacobian(in, dp, dr)) {
		r.pitch = r.roll = r.accuracy = degrees(90.0);
		r.pitch_sigma = r.roll_sigma = degrees(90.0);
		return r;
	}
	// Each uniform term, scaled by its axis's slope, is one term of the angle's
	// error; the Gaussian ones combine into one.
	auto bound = [&](const std::array<double, 3> &d, degrees &sigma, coverage_bound_cache *reuse) {
		std::array<double, 3 * accuracy_terms::max_limits> widths; // the first `count` are set
		std::size_t count = 0;
		double var = 0.0, gvar = 0.0;
		for (std::size_t i = 0; i < 3; ++i) {
			const accuracy_terms &t = r.axis[i];
			const double c = to_g(t.combined).value();
			const double g = to_g(t.gaussian).value();
			var += d[i] * d[i] * c * c;
			gvar += d[i] * d[i] * g * g;
			for (std::size_t j = 0; j < t.limit_count; ++j)
				widths[count++] = std::fabs(d[i]) * to_g(t.limits[j]).value();
		}
		sigma = to_deg(radians(std::sqrt(var)));
		const std::span<const double> w(widths.data(), count);
		const double b = reuse ? reuse->bound(w, std::sqrt(gvar), model.coverage)
				   : coverage_bound(w, std::sqrt(gvar), model.coverage);
		return degrees(std::min(90.0, to_deg(radians(b)).value()));
	};
	r.pitch = bound(dp, r.pitch_sigma, cache ? &cache->pitch : nullptr);
	r.roll = bound(dr, r.roll_sigma, cache ? &cache->roll : nullptr);
	r.accuracy = std::max(r.pitch, r.roll);
	const degrees s = r.pitch >= r.roll ? r.pitch_sigma : r.roll_sigma;
	r.coverage_factor = s.value() > 0.0 ? r.accuracy.value() / s.value() : 0.0;
	return r;
}

degrees angle_error(g_force e, degrees angle)
{
	const double s = std::sin(to_rad(angle).value());
	const double th = asin_clamped(s);
	const double ev = std::fabs(e.value());
	const double up = asin_clamped(s + ev) - th;
	const double down = th - asin_clamped(s - ev);
	return to_deg(radians(std::max(up, down)));
}

} // namespace tilt
