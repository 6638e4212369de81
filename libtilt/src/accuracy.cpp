// SPDX-License-Identifier: MIT
#include "tilt/accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tilt {

namespace {

double asin_clamped(double v)
{
	return std::asin(std::clamp(v, -1.0, 1.0));
}

} // namespace

milli_g offset_variation_at(const calibration &cal, celsius t, const accuracy_model &model)
{
	const double total = model.offset_variation.value();
	if (!cal.calibrated())
		return milli_g(total);
	const double temp_share = total * model.temperature_share;
	const double other = total - temp_share;
	const double span = model.drift_distance.value() > 0.0 ? model.drift_distance.value() : 1.0;

	// No copy of the points: this runs with every reading (10 Hz in tiltd).
	const std::vector<celsius> &points = cal.temperature_points;
	const std::size_t count = points.empty() ? 1 : points.size();
	auto point = [&](std::size_t i) {
		return points.empty() ? cal.reference_temperature.value() : points[i].value();
	};
	double lo = point(0);
	double hi = lo;
	for (std::size_t i = 1; i < count; ++i) {
		lo = std::min(lo, point(i));
		hi = std::max(hi, point(i));
	}
	const double tv = t.value();

	double f;
	if (!(cal.steps & step_temp_offset) || count < 2) {
		double d = std::fabs(tv - point(0));
		for (std::size_t i = 0; i < count; ++i)
			d = std::min(d, std::fabs(tv - point(i)));
		f = std::min(1.0, d / span);
	} else {
		const double outside = tv < lo ? lo - tv : (tv > hi ? tv - hi : 0.0);
		f = std::min(1.0, outside / span);
		if (count == 2)
			f = std::max(model.two_point_fraction, f);
	}
	return milli_g(other + temp_share * f);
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

accuracy_estimate estimate_accuracy(const calibration &cal, milli_g noise_rms, std::size_t averaged,
				    celsius t, degrees angle, const accuracy_model &model)
{
	const bool gain = (cal.steps & (step_flip | step_six_position)) != 0;
	const bool offset = (cal.steps & (step_zero | step_flip | step_six_position)) != 0;
	const bool linear = (cal.steps & step_linearity) != 0;

	budget_inputs in;
	in.sensitivity_error = gain ? milli_g(0.0) : model.sensitivity_error;
	in.initial_offset = offset ? milli_g(0.0) : model.initial_offset;
	// What the fit could not explain stays at every orientation: it is booked
	// with the nonlinearity, the other systematic shape error.
	in.nonlinearity = (linear ? milli_g(0.0) : model.nonlinearity) + cal.residual_rms;
	in.offset_variation = offset_variation_at(cal, t, model);
	in.noise_rms = noise_rms;
	in.averaging = averaged ? averaged : 1;
	in.k_sigma = model.k_sigma;

	accuracy_estimate r;
	r.budget = compute_budget(in);
	r.accuracy = angle_error(to_g(r.budget.total), angle);
	return r;
}

} // namespace tilt
