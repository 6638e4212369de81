// SPDX-License-Identifier: MIT
// The report's content, computed with libtilt's own fits, budget and pipeline, so
// the report shows what tiltd and tiltctl replay would do with this calibration.
#include "report_data.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "commands.hpp"
#include "offline_capture.hpp"
#include "offline_support.hpp"
#include "tilt/accuracy.hpp"
#include "tilt/budget.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/capture_file.hpp"
#include "tilt/error.hpp"
#include "tilt/flip.hpp"
#include "tilt/message_text.hpp"
#include "tilt/part_identity.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/replay_backend.hpp"

namespace tiltctl {

namespace {

using nlohmann::json;
constexpr const char *axis_names[] = {"x", "y", "z"};

json quadratic_json(const tilt::quadratic &q)
{
	return {{"a", q.a}, {"b", q.b}, {"c", q.c}};
}

json part_json(const report_inputs &in)
{
	const auto &cal = in.cal;
	std::vector<double> points;
	for (const auto &t : cal.temperature_points)
		points.push_back(t.value());
	json part{{"file", in.calibration_path},
		  {"model", cal.model},
		  {"serial", cal.serial},
		  {"accel_axes", cal.accel_axes},
		  {"steps", tilt::steps_to_string(cal.steps)},
		  {"created", cal.created},
		  {"reference_temperature_c", cal.reference_temperature.value()},
		  {"temperature_points_c", points},
		  {"residual_rms_mg", cal.residual_rms.value()}};
	if (cal.steps & tilt::step_six_position)
		part["cross_axis"] = cal.cross_axis;
	return part;
}

std::string points_text(const tilt::calibration &cal)
{
	std::string s;
	for (const auto &t : cal.temperature_points)
		s += (s.empty() ? "" : ", ") + format_number(std::round(t.value() * 10.0) / 10.0);
	return s + " °C";
}

// One line per step, in the order the planner applies them.
json method_json(const tilt::calibration &cal)
{
	json steps = json::array();
	auto add = [&](tilt::calibration_step step, const char *name, std::string text) {
		if (cal.steps & step)
			steps.push_back({{"step", name}, {"text", std::move(text)}});
	};
	add(tilt::step_zero, "zero", "Single-point zero: each axis's offset from a level capture, the gain taken as 1.");
	add(tilt::step_flip, "flip",
	    "Two-point ±1 g flip per axis: offset = (A₊ + A₋)/2, gain = (A₊ − A₋)/2.");
	add(tilt::step_six_position, "six-position",
	    "Six-position least squares over ±x, ±y, ±z: offset, gain and the cross-axis matrix.");
	add(tilt::step_temp_offset, "temp-offset",
	    "Temperature compensation of the offset from " +
		    std::to_string(cal.temperature_points.size()) + " points (" + points_text(cal) +
		    "): offset(T) = a·dT² + b·dT + c, dT = T − " +
		    format_number(std::round(cal.reference_temperature.value() * 100.0) / 100.0) + " °C.");
	add(tilt::step_temp_gain, "temp-gain",
	    "The gain over temperature the same way, from the flip pairs at each point.");
	add(tilt::step_linearity, "linearity",
	    "Linearity from captures at known angles: the residual k2·a² + k3·a³ is removed.");
	if (steps.empty())
		steps.push_back({{"step", "uncalibrated"}, {"text", "No step: the part's raw readings."}});
	return steps;
}

// A calibration capture reduced to its mean (the planner's input).
struct position_capture {
	std::string file;
	tilt::capture_result result;
};

// The offset and gain a flip pair gives at each temperature point: the
// measurements behind the fitted curves. "level" counts as "+z", as the planner
// takes it.
void add_flip_points(const std::vector<position_capture> &caps, unsigned axes, json &axis_docs)
{
	std::vector<tilt::capture_result> measured;
	for (const auto &c : caps)
		if (c.result.temperature_known)
			measured.push_back(c.result);
	if (measured.empty())
		return;
	using kind = tilt::position::kind;
	constexpr kind up_of[] = {kind::x_up, kind::y_up, kind::z_up};
	constexpr kind down_of[] = {kind::x_down, kind::y_down, kind::z_down};
	for (const auto &cluster : tilt::cluster_temperatures(measured, tilt::celsius(3.0))) {
		for (unsigned i = 0; i < axes; ++i) {
			double up = 0.0, down = 0.0;
			std::size_t n_up = 0, n_down = 0;
			for (std::size_t m : cluster.members) {
				kind k = measured[m].where.where;
				if (k == kind::level)
					k = kind::z_up;
				if (k == up_of[i]) {
					up += measured[m].mean[i].value();
					++n_up;
				} else if (k == down_of[i]) {
					down += measured[m].mean[i].value();
					++n_down;
				}
			}
			if (n_up == 0 || n_down == 0)
				continue;
			const double a_plus = up / static_cast<double>(n_up);
			const double a_minus = down / static_cast<double>(n_down);
			if (a_plus <= a_minus)
				continue; // swapped or stuck: the planner refuses such a pair
			const auto f = tilt::flip_fit(tilt::g_force(a_plus), tilt::g_force(a_minus));
			const double t = cluster.temperature.value();
			axis_docs[i]["offset_points"].push_back({t, 1000.0 * f.offset.value()});
			axis_docs[i]["gain_points"].push_back({t, 100.0 * (f.gain - 1.0)});
		}
	}
}

// What the calibration leaves of every capture's mean: corrected minus expected.
void add_residual_points(const tilt::calibration &cal, const std::vector<position_capture> &caps,
			 json &axis_docs)
{
	for (const auto &c : caps) {
		const auto &r = c.result;
		const auto corrected = cal.apply(r.mean, r.temperature);
		const auto expected = r.where.expected();
		for (unsigned i = 0; i < cal.accel_axes; ++i)
			axis_docs[i]["residual_points"].push_back(
				{expected[i].value(), 1000.0 * (corrected[i].value() - expected[i].value())});
	}
}

json axes_json(const tilt::calibration &cal, const std::vector<position_capture> &caps)
{
	json axes = json::array();
	const double ref = cal.reference_temperature.value();
	for (unsigned i = 0; i < cal.accel_axes; ++i) {
		const auto &ax = cal.axis[i];
		json offset_curve = json::array(), gain_curve = json::array(), lin_curve = json::array();
		for (double t = report_t_min; t <= report_t_max + 1e-9; t += 1.0) {
			offset_curve.push_back({t, 1000.0 * ax.offset(t - ref)});
			gain_curve.push_back({t, 100.0 * (ax.gain(t - ref) - 1.0)});
		}
		for (int k = -50; k <= 50; ++k) {
			const double a = k / 50.0;
			lin_curve.push_back({a, 1000.0 * (ax.k2 * a * a + ax.k3 * a * a * a)});
		}
		axes.push_back({{"name", axis_names[i]},
				{"offset_g", quadratic_json(ax.offset)},
				{"gain", quadratic_json(ax.gain)},
				{"k2", ax.k2},
				{"k3", ax.k3},
				{"offset_curve", offset_curve},
				{"gain_curve", gain_curve},
				{"linearity_curve", lin_curve},
				{"offset_points", json::array()},
				{"gain_points", json::array()},
				{"residual_points", json::array()}});
	}
	add_flip_points(caps, cal.accel_axes, axes);
	add_residual_points(cal, caps, axes);
	return axes;
}

json budget_column(const std::string &name, const tilt::budget_result &r)
{
	return {{"name", name},
		{"sensitivity_mg", r.sensitivity_error.value()},
		{"initial_offset_mg", r.initial_offset.value()},
		{"nonlinearity_mg", r.nonlinearity.value()},
		{"offset_variation_mg", r.offset_variation.value()},
		{"noise_mg", r.noise.value()},
		{"total_mg", r.total.value()},
		{"worst_case_deg", r.worst_case.value()}};
}

// The article's worst-case Table 1, and this calibration's own 99 % bound for a
// reading at level at the reference temperature, 100 samples averaged, the
// part's specified noise: what tiltd's Accuracy would start from.
json budget_json(const tilt::calibration &cal)
{
	tilt::accuracy_input in;
	in.accel_axes = cal.accel_axes;
	in.averaged = 100;
	in.noise_rms = {tilt::milli_g(4.0), tilt::milli_g(4.0), tilt::milli_g(4.0)};
	const bool temperature_measured = !cal.calibrated() || !cal.temperature_points.empty();
	in.temperature = temperature_measured ? std::optional(cal.reference_temperature) : std::nullopt;
	in.part_identified = !cal.calibrated() || !cal.serial.empty();
	const auto est = tilt::estimate_accuracy(cal, in);
	json terms = json::array();
	for (unsigned i = 0; i < cal.accel_axes; ++i) {
		const auto &t = est.axis[i];
		terms.push_back({{"axis", axis_names[i]},
				 {"sensitivity_mg", t.sensitivity.value()},
				 {"initial_offset_mg", t.initial_offset.value()},
				 {"nonlinearity_mg", t.nonlinearity.value()},
				 {"cross_axis_mg", t.cross_axis.value()},
				 {"temperature_drift_mg", t.temperature_drift.value()},
				 {"other_offset_mg", t.other_offset.value()},
				 {"fit_residual_mg", t.fit_residual.value()},
				 {"noise_mg", t.noise.value()},
				 {"combined_mg", t.combined.value()}});
	}
	return {{"table1",
		 {budget_column("Before", tilt::compute_budget(tilt::table1_before())),
		  budget_column("After", tilt::compute_budget(tilt::table1_after()))}},
		{"accuracy",
		 {{"averaged", in.averaged},
		  {"noise_rms_mg", 4.0},
		  {"temperature_c", in.temperature ? json(in.temperature->value()) : json(nullptr)},
		  {"part_identified", in.part_identified},
		  {"coverage", est.coverage},
		  {"coverage_factor", est.coverage_factor},
		  {"pitch_deg", est.pitch.value()},
		  {"roll_deg", est.roll.value()},
		  {"accuracy_deg", est.accuracy.value()},
		  {"terms", terms}}}};
}

// Errors of the readings of captures of known angles, replayed as tiltctl replay
// does (running mean of `average`, one reading per `average` samples).
struct error_run {
	std::vector<double> pitch, roll, accuracy;
	std::vector<std::string> files;
};

void replay_capture(const std::string &path, const tilt::calibration &cal, std::size_t average,
		    error_run &run)
{
	tilt::replay_backend src(path);
	const auto who = tilt::check_part_identity(tilt::identity_of(cal), tilt::identity_of(src.info()));
	if (!who.usable())
		throw tilt::store_error(path + ": wrong part: " + who.reason);
	if (cal.accel_axes != src.info().accel_axes)
		throw tilt::store_error(path + ": capture of a " + std::to_string(src.info().accel_axes) +
					"-axis part, calibration of a " + std::to_string(cal.accel_axes) +
					"-axis one");
	if (!src.info().has_temperature && (cal.steps & (tilt::step_temp_offset | tilt::step_temp_gain)))
		throw tilt::error(path + ": the capture has no temperatures, but the calibration "
					 "compensates temperature");
	const double true_pitch = *metadata_number(src.metadata(), "pitch_deg");
	const double true_roll = *metadata_number(src.metadata(), "roll_deg");
	tilt::pipeline_config cfg;
	cfg.average_n = average;
	cfg.temperature_measured = src.info().has_temperature;
	cfg.part_identified = !cal.calibrated() || who.verdict == tilt::identity_verdict::match;
	tilt::pipeline p(cfg, cal);
	std::size_t ready = 0;
	const tilt::sample_sink sink = [&](const tilt::sample &s) {
		if (!p.push(s) || ready++ % average != 0)
			return;
		const tilt::reading r = p.current_reading();
		if (!r.valid || !r.stationary)
			return;
		run.pitch.push_back(r.pitch.value() - true_pitch);
		run.roll.push_back(r.roll.value() - true_roll);
		run.accuracy.push_back(r.accuracy.value());
	};
	while (src.read(sink, 4096) == tilt::read_status::ok) {
	}
	run.files.push_back(path);
}

double quantile(std::vector<double> v, double q)
{
	std::sort(v.begin(), v.end());
	const double pos = q * static_cast<double>(v.size() - 1);
	const auto lo = static_cast<std::size_t>(std::floor(pos));
	const std::size_t hi = std::min(lo + 1, v.size() - 1);
	return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

json errors_json(const error_run &run)
{
	if (run.accuracy.empty())
		throw tilt::error("the replayed captures gave no stationary reading: they must hold more "
				  "than --average samples at rest");
	double span = 0.0;
	std::size_t pitch_in = 0, roll_in = 0;
	for (std::size_t k = 0; k < run.accuracy.size(); ++k) {
		span = std::max({span, std::fabs(run.pitch[k]), std::fabs(run.roll[k]), run.accuracy[k]});
		pitch_in += std::fabs(run.pitch[k]) <= run.accuracy[k];
		roll_in += std::fabs(run.roll[k]) <= run.accuracy[k];
	}
	// Symmetric bins reaching past the largest error and the largest Accuracy.
	constexpr int bins = 40;
	const double width = std::max(span * 1.1, 1e-6) * 2.0 / bins;
	const double lo = -width * bins / 2.0;
	std::vector<double> centres(bins);
	std::vector<unsigned> pitch_counts(bins, 0), roll_counts(bins, 0);
	for (int b = 0; b < bins; ++b)
		centres[b] = lo + (b + 0.5) * width;
	auto bin_of = [&](double e) {
		return std::clamp(static_cast<int>(std::floor((e - lo) / width)), 0, bins - 1);
	};
	for (std::size_t k = 0; k < run.accuracy.size(); ++k) {
		++pitch_counts[bin_of(run.pitch[k])];
		++roll_counts[bin_of(run.roll[k])];
	}
	std::vector<double> abs_err;
	for (std::size_t k = 0; k < run.accuracy.size(); ++k) {
		abs_err.push_back(std::fabs(run.pitch[k]));
		abs_err.push_back(std::fabs(run.roll[k]));
	}
	const double n = static_cast<double>(run.accuracy.size());
	return {{"captures", run.files},
		{"readings", run.accuracy.size()},
		{"bin_width_deg", width},
		{"bin_centres_deg", centres},
		{"pitch_counts", pitch_counts},
		{"roll_counts", roll_counts},
		{"accuracy_median_deg", quantile(run.accuracy, 0.5)},
		{"accuracy_min_deg", *std::min_element(run.accuracy.begin(), run.accuracy.end())},
		{"accuracy_max_deg", *std::max_element(run.accuracy.begin(), run.accuracy.end())},
		{"error_median_abs_deg", quantile(abs_err, 0.5)},
		{"error_p99_abs_deg", quantile(abs_err, 0.99)},
		{"error_max_abs_deg", *std::max_element(abs_err.begin(), abs_err.end())},
		{"pitch_within_accuracy", static_cast<double>(pitch_in) / n},
		{"roll_within_accuracy", static_cast<double>(roll_in) / n}};
}

} // namespace

json build_report(const report_inputs &in)
{
	std::vector<position_capture> positions;
	error_run run;
	json captures = json::array();
	part_of_captures part{in.cal.model, in.cal.serial, in.cal.accel_axes};
	for (const auto &path : in.captures) {
		tilt::capture_metadata meta;
		{
			const tilt::capture_reader reader(path);
			meta = reader.metadata();
		}
		const bool known_angles = metadata_number(meta, "pitch_deg") && metadata_number(meta, "roll_deg");
		if (!meta.position.empty()) {
			positions.push_back({path, reduce_capture_file(path, "", 0, part)});
			const auto &r = positions.back().result;
			captures.push_back({{"file", path},
					    {"kind", "calibration"},
					    {"position", tilt::to_string(r.where)},
					    {"temperature_c", r.temperature_known ? json(r.temperature.value())
										   : json(nullptr)},
					    {"samples", r.samples}});
		} else if (known_angles) {
			const std::size_t before = run.accuracy.size();
			replay_capture(path, in.cal, in.average, run);
			captures.push_back({{"file", path},
					    {"kind", "replay"},
					    {"pitch_deg", *metadata_number(meta, "pitch_deg")},
					    {"roll_deg", *metadata_number(meta, "roll_deg")},
					    {"readings", run.accuracy.size() - before}});
		} else {
			throw usage_error(path + ": neither a calibration capture ('# position=') nor one "
						 "of known angles ('# pitch_deg=' and '# roll_deg='): the "
						 "report has no use for it");
		}
	}
	json doc{{"part", part_json(in)},
		 {"method", method_json(in.cal)},
		 {"axes", axes_json(in.cal, positions)},
		 {"captures", captures},
		 {"budget", budget_json(in.cal)},
		 {"errors", run.files.empty() ? json(nullptr) : errors_json(run)}};
	return doc;
}

} // namespace tiltctl
