// SPDX-License-Identifier: MIT
#include "tilt/calibrate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <string>

#include "least_squares.hpp"
#include "tilt/error.hpp"
#include "tilt/flip.hpp"
#include "tilt/linearity.hpp"
#include "tilt/message_text.hpp"
#include "tilt/orientation_check.hpp"
#include "tilt/six_position.hpp"
#include "tilt/temperature.hpp"

namespace tilt {

calibration_method parse_calibration_method(std::string_view name)
{
	if (name == "auto")
		return calibration_method::automatic;
	if (name == "zero")
		return calibration_method::zero;
	if (name == "flip")
		return calibration_method::flip;
	if (name == "six-position")
		return calibration_method::six_position;
	throw calibration_error("unknown calibration method " + tilt::quoted_text(name) +
				" (use auto, zero, flip or six-position)");
}

std::string to_string(calibration_method m)
{
	switch (m) {
	case calibration_method::automatic:
		return "auto";
	case calibration_method::zero:
		return "zero";
	case calibration_method::flip:
		return "flip";
	case calibration_method::six_position:
		break;
	}
	return "six-position";
}

std::vector<temperature_cluster> cluster_temperatures(const std::vector<capture_result> &captures,
						      celsius tolerance)
{
	std::vector<std::size_t> order(captures.size());
	for (std::size_t i = 0; i < order.size(); ++i)
		order[i] = i;
	std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
		return captures[a].temperature < captures[b].temperature;
	});
	// Greedy over the sorted temperatures: a point spans at most 2 × tolerance,
	// so every member is within ± tolerance of the point's centre.
	std::vector<temperature_cluster> out;
	double first = 0.0;
	for (std::size_t i : order) {
		const double t = captures[i].temperature.value();
		if (out.empty() || t - first > 2.0 * tolerance.value()) {
			out.push_back({celsius(0.0), {}});
			first = t;
		}
		out.back().members.push_back(i);
	}
	for (auto &c : out) {
		double s = 0.0;
		for (std::size_t i : c.members)
			s += captures[i].temperature.value();
		c.temperature = celsius(s / static_cast<double>(c.members.size()));
	}
	return out;
}

namespace {

// What the calibration leaves of each capture (calibrated mean − expected, g, per
// axis): one apply() per capture, for both residual figures.
std::vector<std::array<double, 3>> capture_errors(const calibration &cal,
						  const std::vector<capture_result> &captures)
{
	std::vector<std::array<double, 3>> out;
	out.reserve(captures.size());
	for (const auto &c : captures) {
		const auto a = cal.apply(c.mean, c.temperature);
		const auto e = c.where.expected();
		out.push_back({a[0].value() - e[0].value(), a[1].value() - e[1].value(),
			       a[2].value() - e[2].value()});
	}
	return out;
}

milli_g pooled_rms(const std::vector<std::array<double, 3>> &errors, unsigned axes)
{
	double sq = 0.0;
	std::size_t count = 0;
	for (const auto &r : errors)
		for (unsigned i = 0; i < axes; ++i) {
			sq += r[i] * r[i];
			++count;
		}
	return milli_g(count ? 1000.0 * std::sqrt(sq / static_cast<double>(count)) : 0.0);
}

std::array<std::vector<residual_point>, 3> per_position(const std::vector<std::array<double, 3>> &errors,
							const std::vector<capture_result> &captures,
							unsigned axes)
{
	std::array<std::vector<residual_point>, 3> out{};
	for (unsigned i = 0; i < axes; ++i) {
		// (expected, r²) per capture, then one rms per expected value.
		std::vector<std::pair<double, double>> r;
		for (std::size_t k = 0; k < captures.size(); ++k)
			r.emplace_back(captures[k].where.expected()[i].value(),
				       1e6 * errors[k][i] * errors[k][i]);
		std::sort(r.begin(), r.end());
		for (std::size_t k = 0; k < r.size();) {
			std::size_t m = k;
			double sq = 0.0;
			// Captures at one position (expected values within 1 mg) are one point.
			while (m < r.size() && r[m].first - r[k].first < 1e-3)
				sq += r[m++].second;
			out[i].push_back({g_force(r[k].first),
					  milli_g(std::sqrt(sq / static_cast<double>(m - k)))});
			k = m;
		}
		// More positions than a file keeps: the axis counts residual_rms.
		if (out[i].size() > max_residual_points)
			out[i].clear();
	}
	return out;
}

} // namespace

milli_g capture_residual_rms(const calibration &cal, const std::vector<capture_result> &captures)
{
	return pooled_rms(capture_errors(cal, captures), std::min(cal.accel_axes, 3u));
}

std::array<std::vector<residual_point>, 3> capture_residuals(const calibration &cal,
							     const std::vector<capture_result> &captures)
{
	return per_position(capture_errors(cal, captures), captures, std::min(cal.accel_axes, 3u));
}

namespace {

using kind = position::kind;
constexpr char axis_name[] = {'x', 'y', 'z'};

std::string fmt_temp(double v)
{
	char buf[32];
	std::snprintf(buf, sizeof buf, "%.1f °C", v);
	return buf;
}

std::string now_iso8601()
{
	const std::time_t t = std::time(nullptr);
	std::tm tm{};
	gmtime_r(&t, &tm);
	char buf[32];
	std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
	return buf;
}

// The captures of one temperature point, averaged per position. "level" is
// the same orientation as "+z" and is merged into it.
class point_view {
public:
	point_view(const std::vector<capture_result> &all, const temperature_cluster &c)
		: temperature_(c.temperature)
	{
		std::map<std::string, std::pair<std::array<double, 3>, std::size_t>> sums;
		for (std::size_t i : c.members) {
			const auto &cap = all[i];
			position p = cap.where;
			if (p.where == kind::level)
				p.where = kind::z_up;
			names_.push_back(to_string(cap.where));
			auto &[s, n] = sums[to_string(p)];
			for (std::size_t k = 0; k < 3; ++k)
				s[k] += cap.mean[k].value();
			++n;
			if (std::none_of(positions_.begin(), positions_.end(),
					 [&](const position &q) { return q == p; }))
				positions_.push_back(p);
		}
		for (const auto &p : positions_) {
			const auto &[s, n] = sums[to_string(p)];
			std::array<double, 3> m{};
			for (std::size_t k = 0; k < 3; ++k)
				m[k] = s[k] / static_cast<double>(n);
			means_.push_back(m);
		}
		std::sort(names_.begin(), names_.end());
		names_.erase(std::unique(names_.begin(), names_.end()), names_.end());
	}

	[[nodiscard]] std::optional<std::array<double, 3>> mean(kind k) const
	{
		for (std::size_t i = 0; i < positions_.size(); ++i)
			if (positions_[i].where == k)
				return means_[i];
		return std::nullopt;
	}
	[[nodiscard]] const std::vector<position> &positions() const { return positions_; }
	[[nodiscard]] const std::array<double, 3> &mean_at(std::size_t i) const { return means_[i]; }
	[[nodiscard]] celsius temperature() const { return temperature_; }

	[[nodiscard]] std::string have() const
	{
		std::string s;
		for (const auto &n : names_)
			s += (s.empty() ? "" : ", ") + n;
		return s.empty() ? "nothing" : s;
	}
	[[nodiscard]] std::string where() const { return fmt_temp(temperature_.value()); }

private:
	celsius temperature_;
	std::vector<position> positions_;
	std::vector<std::array<double, 3>> means_;
	std::vector<std::string> names_;
};

constexpr kind up_of[] = {kind::x_up, kind::y_up, kind::z_up};
constexpr kind down_of[] = {kind::x_down, kind::y_down, kind::z_down};

bool has_pair(const point_view &p, unsigned ax)
{
	return p.mean(up_of[ax]) && p.mean(down_of[ax]);
}

bool has_all_pairs(const point_view &p, unsigned n)
{
	for (unsigned i = 0; i < n; ++i)
		if (!has_pair(p, i))
			return false;
	return true;
}

std::string pair_names(unsigned ax)
{
	const char c = axis_name[ax];
	return std::string("+") + c + " and -" + c + (ax == 2 ? " (or level)" : "");
}

void check_orientations(const std::vector<capture_result> &captures, unsigned n,
			const error_model &limits)
{
	for (std::size_t i = 0; i < captures.size(); ++i) {
		try {
			check_orientation(captures[i], n, limits);
		} catch (const implausible_capture_error &e) {
			throw implausible_capture_error("capture " + std::to_string(i + 1) + " of " +
							std::to_string(captures.size()) + ": " +
							e.what());
		}
	}
}

std::vector<std::size_t> all_indices(std::size_t n)
{
	std::vector<std::size_t> v(n);
	for (std::size_t i = 0; i < n; ++i)
		v[i] = i;
	return v;
}

// Whether the captures' temperatures were measured: all of them or none, a mix
// is refused.
bool temperatures_known(const std::vector<capture_result> &captures)
{
	const bool first = captures.front().temperature_known;
	for (std::size_t i = 1; i < captures.size(); ++i)
		if (captures[i].temperature_known != first)
			throw calibration_error(
				"capture " + std::to_string(i + 1) + " (" + to_string(captures[i].where) +
				") " + (first ? "has no temperature, but capture 1 has one"
					      : "has a temperature, but capture 1 has none") +
				": a calibration either knows the temperature of every capture or of "
				"none");
	return first;
}

calibration_method choose_method(calibration_method asked, const point_view &ref, unsigned n)
{
	if (asked != calibration_method::automatic)
		return asked;
	if (n == 3 && has_all_pairs(ref, 3))
		return calibration_method::six_position;
	if (has_all_pairs(ref, n))
		return calibration_method::flip;
	if (ref.mean(kind::z_up))
		return calibration_method::zero;
	throw calibration_error("no calibration possible from the captures at " + ref.where() +
				" (have: " + ref.have() + "): capture level for a zero-offset "
				"calibration, or ±x, ±y" + (n == 3 ? ", ±z" : "") +
				" for a flip calibration");
}

// Offset, gain and cross-axis at the reference point; sets the method's step.
void calibrate_reference(calibration_method method, const point_view &ref, unsigned n,
			 calibration &cal)
{
	switch (method) {
	case calibration_method::automatic:
	case calibration_method::zero: {
		const auto level = ref.mean(kind::z_up);
		if (!level)
			throw calibration_error("zero calibration needs a level capture at " +
						ref.where() + "; have: " + ref.have());
		const auto off = zero_g_offsets({g_force((*level)[0]), g_force((*level)[1]),
						 g_force((*level)[2])},
						axis_z, n);
		for (unsigned i = 0; i < n; ++i)
			cal.axis[i].offset.c = off[i].value();
		cal.steps |= step_zero;
		return;
	}
	case calibration_method::flip:
		for (unsigned i = 0; i < n; ++i) {
			if (!has_pair(ref, i))
				throw calibration_error(std::string("flip calibration of axis ") +
							axis_name[i] + " needs captures at " +
							pair_names(i) + " at " + ref.where() +
							"; have: " + ref.have());
			const auto f = flip_fit(g_force((*ref.mean(up_of[i]))[i]),
						g_force((*ref.mean(down_of[i]))[i]));
			cal.axis[i].offset.c = f.offset.value();
			cal.axis[i].gain.c = f.gain;
		}
		cal.steps |= step_flip;
		return;
	case calibration_method::six_position:
		break;
	}
	if (n != 3)
		throw calibration_error("six-position calibration needs a 3-axis part; this one has " +
					std::to_string(n) + " axes (use flip)");
	std::vector<orientation_mean> obs;
	for (std::size_t i = 0; i < ref.positions().size(); ++i) {
		const auto &p = ref.positions()[i];
		if (p.tilted())
			continue; // nonlinearity is fitted separately, after W
		const auto &m = ref.mean_at(i);
		obs.push_back({{g_force(m[0]), g_force(m[1]), g_force(m[2])}, p.expected()});
	}
	for (unsigned i = 0; i < 3; ++i)
		if (!has_pair(ref, i))
			throw calibration_error(std::string("six-position calibration needs captures at "
							    "+x, -x, +y, -y, +z (or level) and -z at ") +
						ref.where() + "; missing " + pair_names(i) +
						"; have: " + ref.have());
	store_six_position(fit_six_position(obs), cal);
	cal.steps |= step_six_position;
}

// Per-axis offset (and gain where a ±1 g pair exists) at a temperature point,
// using the reference gain and cross-axis to know what each orientation should
// read: raw = offset + gain · (C⁻¹ · expected).
struct point_coefficients {
	std::array<double, 3> offset{};
	std::array<double, 3> gain{};
	bool all_gains = true;
};

point_coefficients coefficients_at(const point_view &p, const calibration &ref, unsigned n)
{
	const auto inv = detail::inverse3(ref.cross_axis, 1e-6);
	if (!inv)
		throw calibration_error("the cross-axis matrix of the reference calibration is singular");
	const matrix3 &ci = *inv;
	point_coefficients pc;
	bool any_plain = false;
	for (const auto &q : p.positions())
		any_plain = any_plain || !q.tilted();
	for (unsigned i = 0; i < n; ++i) {
		const double g = ref.axis[i].gain.c;
		if (has_pair(p, i)) {
			const double up = (*p.mean(up_of[i]))[i];
			const double down = (*p.mean(down_of[i]))[i];
			pc.offset[i] = (up + down) / 2.0;
			pc.gain[i] = (up - down) / 2.0 / ci[i][i];
			continue;
		}
		pc.all_gains = false;
		pc.gain[i] = g;
		double s = 0.0;
		std::size_t k = 0;
		for (std::size_t j = 0; j < p.positions().size(); ++j) {
			const auto &pos = p.positions()[j];
			if (any_plain && pos.tilted())
				continue;
			const auto e = pos.expected();
			double u = 0.0;
			for (unsigned m = 0; m < 3; ++m)
				u += ci[i][m] * e[m].value();
			s += p.mean_at(j)[i] - g * u;
			++k;
		}
		pc.offset[i] = s / static_cast<double>(k);
	}
	return pc;
}

void compensate_temperature(const std::vector<point_view> &points, std::size_t ref_index,
			    unsigned n, calibration &cal)
{
	std::vector<point_coefficients> pcs;
	bool gains = true;
	for (std::size_t k = 0; k < points.size(); ++k) {
		pcs.push_back(coefficients_at(points[k], cal, n));
		gains = gains && pcs.back().all_gains;
	}
	// The reference point keeps what the method computed there; the others
	// move by the change of the same estimate between the points. The method's
	// own estimate (a least-squares W, a level offset) and the per-point one
	// (pair midpoints) differ by a bias — e.g. a square nonlinearity shifts a
	// midpoint — that is the same at every temperature and cancels here.
	const point_coefficients at_ref = pcs[ref_index];
	for (std::size_t k = 0; k < pcs.size(); ++k)
		for (unsigned i = 0; i < n; ++i) {
			pcs[k].offset[i] = cal.axis[i].offset.c + (pcs[k].offset[i] - at_ref.offset[i]);
			pcs[k].gain[i] = cal.axis[i].gain.c * (pcs[k].gain[i] / at_ref.gain[i]);
		}
	for (unsigned i = 0; i < n; ++i) {
		std::vector<temperature_point> off, gain;
		for (std::size_t k = 0; k < points.size(); ++k) {
			off.push_back({points[k].temperature(), pcs[k].offset[i]});
			gain.push_back({points[k].temperature(), pcs[k].gain[i]});
		}
		cal.axis[i].offset = fit_temperature(off, cal.reference_temperature).poly;
		if (gains)
			cal.axis[i].gain = fit_temperature(gain, cal.reference_temperature).poly;
	}
	cal.steps |= step_temp_offset;
	if (gains && (cal.steps & (step_flip | step_six_position)))
		cal.steps |= step_temp_gain;
}

void fit_linearity_axes(const std::vector<capture_result> &captures, unsigned n, calibration &cal)
{
	std::string why;
	bool any = false;
	const calibration base = cal;
	for (unsigned i = 0; i < n; ++i) {
		// The polynomial is fitted over the range the angle captures span on this
		// axis (with the 0 g points inside it), not out to the ±1 g flips: a cubic
		// cannot follow a nonlinearity that bends back to 0 at ±1 g (an even
		// u²(1 − u²) shape), and a fit through ±1 g would then leave most of it
		// where the part is used, within the tilt range. Outside that range the
		// correction is extrapolated. Otherwise the span is 0 and all points are
		// fitted (which the fit refuses without an angle on this axis).
		// Only where the angles reach both signs: a one-sided span (z, which
		// reads cos θ) would be extrapolated to the other side.
		double lo = 0.0;
		double hi = 0.0;
		for (const auto &c : captures)
			if (c.where.tilted()) {
				lo = std::min(lo, c.where.expected()[i].value());
				hi = std::max(hi, c.where.expected()[i].value());
			}
		const double span = lo < -0.05 && hi > 0.05 ? std::max(-lo, hi) : 0.0;
		std::vector<linearity_point> all;
		std::vector<linearity_point> in_range;
		for (const auto &c : captures) {
			const auto a = base.apply(c.mean, c.temperature);
			const linearity_point p{a[i], c.where.expected()[i]};
			all.push_back(p);
			if (std::fabs(p.expected.value()) <= span + 1e-9)
				in_range.push_back(p);
		}
		try {
			linearity_fit fit;
			try {
				fit = fit_linearity(in_range);
			} catch (const calibration_error &) {
				fit = fit_linearity(all);
			}
			store_linearity(fit, static_cast<axis>(i), cal);
			any = true;
		} catch (const calibration_error &e) {
			why += std::string(why.empty() ? "" : "; ") + "axis " + axis_name[i] + ": " +
			       e.what();
		}
	}
	if (!any)
		throw calibration_error("angle captures were given but no axis allows a linearity fit (" +
					why + ")");
	cal.steps |= step_linearity;
}

} // namespace

calibration calibrate(const std::vector<capture_result> &captures, const calibrate_options &options)
{
	const unsigned n = std::min(options.accel_axes, 3u);
	if (n < 1)
		throw calibration_error("calibration needs a part with at least one accelerometer axis");
	if (captures.empty())
		throw calibration_error("no captures to calibrate from: capture at least level");
	check_orientations(captures, n, options.limits);
	const bool measured = temperatures_known(captures);

	// Without a measured temperature every capture is one point, and nothing
	// is compensated: the placeholders are all alike, never a real spread.
	const auto clusters = measured ? cluster_temperatures(captures, options.cluster_tolerance)
				       : std::vector<temperature_cluster>{
						 {celsius(25.0), all_indices(captures.size())}};
	std::vector<point_view> points;
	for (const auto &c : clusters)
		points.emplace_back(captures, c);
	std::size_t ref = 0;
	for (std::size_t k = 1; k < points.size(); ++k)
		if (std::fabs(points[k].temperature().value() - 25.0) <
		    std::fabs(points[ref].temperature().value() - 25.0))
			ref = k;

	calibration cal;
	cal.model = options.model;
	cal.serial = options.serial;
	cal.accel_axes = n;
	// No measured temperature: no temperature point; the reference is only the
	// origin of the (constant) polynomials, the nominal 25 °C.
	cal.reference_temperature = measured ? points[ref].temperature() : error_model::t_ref;
	if (measured)
		for (const auto &p : points)
			cal.temperature_points.push_back(p.temperature());

	calibrate_reference(choose_method(options.method, points[ref], n), points[ref], n, cal);
	if (points.size() >= 2)
		compensate_temperature(points, ref, n, cal);
	if (std::any_of(captures.begin(), captures.end(),
			[](const capture_result &c) { return c.where.tilted(); }))
		fit_linearity_axes(captures, n, cal);

	const auto errors = capture_errors(cal, captures);
	cal.residual_rms = pooled_rms(errors, std::min(cal.accel_axes, 3u));
	cal.residuals = per_position(errors, captures, std::min(cal.accel_axes, 3u));
	cal.created = options.created.empty() ? now_iso8601() : options.created;
	return cal;
}

} // namespace tilt
