// SPDX-License-Identifier: MIT
#include "tilt/budget.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace tilt {

budget_result compute_budget(const budget_inputs &in)
{
	budget_result r;
	r.inputs = in;
	r.sensitivity_error = in.sensitivity_error;
	r.initial_offset = in.initial_offset;
	r.nonlinearity = in.nonlinearity;
	r.offset_variation = in.offset_variation;
	const double n = static_cast<double>(in.averaging ? in.averaging : 1);
	r.noise = milli_g(in.k_sigma * in.noise_rms.value() / std::sqrt(n));
	// Worst case: every contribution at its limit with the same sign.
	r.total = r.sensitivity_error + r.initial_offset + r.nonlinearity + r.offset_variation +
		  r.noise;
	const double e = to_g(r.total).value();
	r.worst_case = e >= 1.0 ? degrees(90.0) : to_deg(radians(std::asin(e)));
	return r;
}

budget_inputs table1_before()
{
	// Noise 24 mg is 6σ of 4 mg rms per sample at 1 kSPS: 100× averaging gives
	// the article's 0.4 mg rms and 2.4 mg peak.
	return {milli_g(30.0), milli_g(15.0), milli_g(10.0), milli_g(50.0), milli_g(4.0), 1, 6.0};
}

budget_inputs table1_after()
{
	// Two-point calibration removes sensitivity and initial offset; three-point
	// temperature compensation removes the 80 % of the 50 mg offset variation
	// that is due to temperature; nonlinearity is left as it is.
	return {milli_g(0.0), milli_g(0.0), milli_g(10.0), milli_g(10.0), milli_g(4.0), 100, 6.0};
}

double inverse_normal_cdf(double p)
{
	if (!(p > 0.0 && p < 1.0))
		throw std::domain_error("inverse_normal_cdf: p must be in (0, 1)");
	// Peter J. Acklam's coefficients.
	static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
				       -2.759285104469687e+02, 1.383577518672690e+02,
				       -3.066479806614716e+01, 2.506628277459239e+00};
	static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
				       -1.556989798598866e+02, 6.680131188771972e+01,
				       -1.328068155288572e+01};
	static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
				       -2.400758277161838e+00, -2.549732539343734e+00,
				       4.374664141464968e+00,  2.938163982698783e+00};
	static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
				       2.445134137142996e+00, 3.754408661907416e+00};
	constexpr double low = 0.02425;
	double x;
	if (p < low) {
		const double q = std::sqrt(-2.0 * std::log(p));
		x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
		    ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
	} else if (p <= 1.0 - low) {
		const double q = p - 0.5;
		const double r = q * q;
		x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
		    (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
	} else {
		const double q = std::sqrt(-2.0 * std::log1p(-p));
		x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
		    ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
	}
	// One Halley step on Φ(x) − p, with Φ from erfc so the tails keep their
	// relative precision: the approximation's 1.15e-9 becomes ~1e-15.
	const double e = 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
	const double u = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(x * x / 2.0);
	return x - u / (1.0 + x * u / 2.0);
}

double k_sigma_for_probability(double r)
{
	if (!(r > 0.0 && r < 1.0))
		throw std::domain_error("k_sigma_for_probability: r must be in (0, 1)");
	// Two-sided: P(|z| > k) = r ⇔ Φ(−k) = r/2; the lower tail keeps precision.
	return -inverse_normal_cdf(r / 2.0);
}

double k_sigma_for_mission(double runs, double exceedances)
{
	if (!(runs > 0.0) || !(exceedances > 0.0) || exceedances >= runs)
		throw std::domain_error("k_sigma_for_mission: need 0 < exceedances < runs");
	return k_sigma_for_probability(exceedances / runs);
}

std::string format_budget_table(const std::vector<std::pair<std::string, budget_result>> &columns)
{
	constexpr int label_w = 26;
	constexpr int col_w = 20;
	std::string out;
	char buf[128];
	auto label = [&](const char *l) {
		std::snprintf(buf, sizeof buf, "%-*s", label_w, l);
		out += buf;
	};
	label("Error contribution");
	for (const auto &[name, r] : columns) {
		std::snprintf(buf, sizeof buf, " %*s", col_w, name.c_str());
		out += buf;
	}
	out += '\n';
	auto row = [&](const char *l, auto get) {
		label(l);
		for (const auto &[name, r] : columns) {
			std::snprintf(buf, sizeof buf, " %*.1f mg", col_w - 3, get(r).value());
			out += buf;
		}
		out += '\n';
	};
	row("Sensitivity error", [](const budget_result &r) { return r.sensitivity_error; });
	row("Initial absolute offset", [](const budget_result &r) { return r.initial_offset; });
	row("Nonlinearity", [](const budget_result &r) { return r.nonlinearity; });
	row("Total offset variation", [](const budget_result &r) { return r.offset_variation; });
	label("Noise");
	for (const auto &[name, r] : columns) {
		std::snprintf(buf, sizeof buf, " %*.1f mg", col_w - 3, r.noise.value());
		out += buf;
	}
	out += '\n';
	label("  (k·rms/sqrt(n))");
	for (const auto &[name, r] : columns) {
		char cell[64];
		std::snprintf(cell, sizeof cell, "%.3g*%.3g/sqrt(%zu)", r.inputs.k_sigma,
			      r.inputs.noise_rms.value(), r.inputs.averaging);
		std::snprintf(buf, sizeof buf, " %*s", col_w, cell);
		out += buf;
	}
	out += '\n';
	row("Total error", [](const budget_result &r) { return r.total; });
	label("Accuracy (worst case)");
	for (const auto &[name, r] : columns) {
		std::snprintf(buf, sizeof buf, " %*.2f deg", col_w - 4, r.worst_case.value());
		out += buf;
	}
	out += '\n';
	return out;
}

} // namespace tilt
