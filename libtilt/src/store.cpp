// SPDX-License-Identifier: MIT
#include "tilt/store.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

#include "tilt/atomic_file.hpp"
#include "tilt/crc32.hpp"
#include "tilt/error.hpp"
#include "tilt/message_text.hpp"
#include "tilt/read_file.hpp"
#include "tilt/utf8.hpp"

namespace tilt {

namespace {

using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

constexpr std::array<const char *, 3> axis_names{"x", "y", "z"};
constexpr std::array<const char *, 3> quadratic_keys{"a", "b", "c"};
constexpr std::array<const char *, 5> axis_keys{"offset_g", "gain", "k2", "k3", "residuals"};
constexpr std::array<const char *, 2> residual_keys{"expected_g", "rms_mg"};
constexpr std::array<const char *, 13> top_keys{
	"format", "version", "model", "serial", "accel_axes", "steps",
	"reference_temperature_c", "temperature_points_c", "axes", "cross_axis",
	"residual_rms_mg", "created", "crc32"};

// Plausibility limits. Wide enough for any real part, narrow enough that a value
// written by a bug or a bit flip beyond the CRC's reach is caught.
constexpr double t_lo = -60.0, t_hi = 150.0;         // °C, temperatures stored
constexpr double t_use_lo = -40.0, t_use_hi = 105.0; // °C, where gain/offset must hold
constexpr double gain_lo = 0.5, gain_hi = 2.0;
constexpr double offset_max = 2.0;    // g: the part's range
constexpr double linearity_max = 0.5; // k2, k3
constexpr double cross_diag_lo = 0.5, cross_diag_hi = 2.0, cross_off_max = 0.5;
constexpr double residual_max = 1000.0; // mg

std::string fmt(double v)
{
	char buf[32];
	std::snprintf(buf, sizeof(buf), "%.6g", v);
	return buf;
}

// Extremes of a quadratic of dT over the temperatures where it is used.
std::array<double, 2> quadratic_range(const quadratic &q, double ref)
{
	const double d0 = t_use_lo - ref, d1 = t_use_hi - ref;
	double lo = std::min(q(d0), q(d1)), hi = std::max(q(d0), q(d1));
	if (q.a != 0.0) {
		const double dv = -q.b / (2.0 * q.a);
		if (dv > d0 && dv < d1) {
			lo = std::min(lo, q(dv));
			hi = std::max(hi, q(dv));
		}
	}
	return {lo, hi};
}

void check_finite(double v, const std::string &field)
{
	if (!std::isfinite(v))
		throw store_error("value out of range: " + field + " is not a finite number");
}

void check_text(const std::string &v, const char *field)
{
	const std::string problem = utf8_problem(v);
	if (!problem.empty())
		throw store_error(std::string("field '") + field + "' is not UTF-8 text (" + problem + ")");
}

// The steps label is what status shows and what the accuracy estimate believes
// was corrected; it must say what the coefficients hold. A label that claims
// less hides a calibration that is applied ("uncalibrated" while six-position
// coefficients act); one that claims more promises an accuracy nobody earned.
void check_steps_match(const calibration &cal)
{
	const unsigned n = cal.accel_axes;
	std::string offset, gain, cross, temp_offset, temp_gain, linear; // first field with it
	auto note = [](std::string &first, bool present, const std::string &field) {
		if (present && first.empty())
			first = field;
	};
	for (unsigned i = 0; i < n; ++i) {
		const auto &ax = cal.axis[i];
		const std::string base = std::string("axes.") + axis_names[i] + ".";
		note(offset, ax.offset.c != 0.0, base + "offset_g.c");
		note(gain, ax.gain.c != 1.0, base + "gain.c");
		note(temp_offset, ax.offset.a != 0.0 || ax.offset.b != 0.0, base + "offset_g.a/b");
		note(temp_gain, ax.gain.a != 0.0 || ax.gain.b != 0.0, base + "gain.a/b");
		note(linear, ax.k2 != 0.0 || ax.k3 != 0.0, base + "k2/k3");
		for (unsigned j = 0; j < n; ++j)
			note(cross, cal.cross_axis[i][j] != (i == j ? 1.0 : 0.0),
			     "cross_axis[" + std::to_string(i) + "][" + std::to_string(j) + "]");
	}
	const auto claims = [&](std::uint32_t bits) { return (cal.steps & bits) != 0; };
	const auto mismatch = [&](const std::string &why) {
		return store_error("steps \"" + steps_to_string(cal.steps) +
				   "\" do not match the coefficients: " + why);
	};
	struct rule {
		const std::string &field; // empty: the coefficient is absent
		std::uint32_t steps;      // the steps that fit it
		const char *what;
		const char *by;
	};
	const rule rules[] = {
		{offset, step_zero | step_flip | step_six_position, "an offset", "zero, flip or six-position"},
		{gain, step_flip | step_six_position, "a gain", "flip or six-position"},
		{cross, step_six_position, "a cross-axis term", "six-position"},
		{temp_offset, step_temp_offset, "an offset tempco", "temp-offset"},
		{temp_gain, step_temp_gain, "a gain tempco", "temp-gain"},
		{linear, step_linearity, "a nonlinearity", "linearity"},
	};
	for (const auto &r : rules)
		if (!r.field.empty() && !claims(r.steps))
			throw mismatch(r.field + " holds " + r.what + ", which only " + r.by + " can fit");

	struct claim {
		std::uint32_t step;
		const char *name;
		const std::string &field;
		const char *needs;
	};
	const claim claimed[] = {
		{step_zero, "zero", offset, "offset (offset_g.c) on any axis"},
		{step_flip, "flip", offset, "offset (offset_g.c) on any axis"},
		{step_flip, "flip", gain, "gain (gain.c) other than 1 on any axis"},
		{step_six_position, "six-position", offset, "offset (offset_g.c) on any axis"},
		{step_six_position, "six-position", gain, "gain (gain.c) other than 1 on any axis"},
		{step_six_position, "six-position", cross, "cross-axis terms (cross_axis)"},
		{step_temp_offset, "temp-offset", temp_offset, "offset tempcos (offset_g.a/b)"},
		{step_temp_gain, "temp-gain", temp_gain, "gain tempcos (gain.a/b)"},
		{step_linearity, "linearity", linear, "nonlinearity terms (k2/k3)"},
	};
	for (const auto &c : claimed)
		if ((cal.steps & c.step) && c.field.empty())
			throw mismatch(std::string(c.name) + " is claimed but the coefficients hold no " +
				       c.needs);
	if (claims(step_temp_gain) && !claims(step_flip | step_six_position))
		throw mismatch("temp-gain is claimed without the flip or six-position that fits a gain");
}

// Everything a calibration must satisfy to be used; the message names the field.
void validate(const calibration &cal)
{
	check_text(cal.model, "model");
	check_text(cal.serial, "serial");
	check_text(cal.created, "created");
	auto out_of_range = [](const std::string &what) {
		return store_error("value out of range: " + what);
	};
	if (cal.accel_axes != 2 && cal.accel_axes != 3)
		throw out_of_range("accel_axes is " + std::to_string(cal.accel_axes) +
				   " (must be 2 or 3)");
	try {
		if (steps_from_string(steps_to_string(cal.steps)) != cal.steps)
			throw out_of_range("steps has unknown bits");
	} catch (const calibration_error &e) {
		throw out_of_range(std::string("steps: ") + e.what());
	}
	check_steps_match(cal);
	const double ref = cal.reference_temperature.value();
	check_finite(ref, "reference_temperature_c");
	if (ref < t_lo || ref > t_hi)
		throw out_of_range("reference_temperature_c is " + fmt(ref) + " °C (expected " +
				   fmt(t_lo) + "…" + fmt(t_hi) + ")");
	for (std::size_t k = 0; k < cal.temperature_points.size(); ++k) {
		const double t = cal.temperature_points[k].value();
		const std::string f = "temperature_points_c[" + std::to_string(k) + "]";
		check_finite(t, f);
		if (t < t_lo || t > t_hi)
			throw out_of_range(f + " is " + fmt(t) + " °C (expected " + fmt(t_lo) + "…" +
					   fmt(t_hi) + ")");
	}
	for (std::size_t i = 0; i < 3; ++i) {
		const auto &ax = cal.axis[i];
		const std::string base = std::string("axes.") + axis_names[i] + ".";
		for (std::size_t k = 0; k < 3; ++k) {
			check_finite(std::array{ax.offset.a, ax.offset.b, ax.offset.c}[k],
				     base + "offset_g." + quadratic_keys[k]);
			check_finite(std::array{ax.gain.a, ax.gain.b, ax.gain.c}[k],
				     base + "gain." + quadratic_keys[k]);
		}
		check_finite(ax.k2, base + "k2");
		check_finite(ax.k3, base + "k3");
		if (ax.gain.c <= 0.0)
			throw out_of_range(base + "gain.c is " + fmt(ax.gain.c) + " (a gain must be > 0)");
		const auto g = quadratic_range(ax.gain, ref);
		if (g[0] < gain_lo || g[1] > gain_hi)
			throw out_of_range(base + "gain spans " + fmt(g[0]) + "…" + fmt(g[1]) +
					   " over -40…105 °C (expected within " + fmt(gain_lo) +
					   "…" + fmt(gain_hi) + ")");
		const auto o = quadratic_range(ax.offset, ref);
		if (std::max(-o[0], o[1]) > offset_max)
			throw out_of_range(base + "offset_g spans " + fmt(o[0]) + "…" + fmt(o[1]) +
					   " g over -40…105 °C (beyond the ±2 g range)");
		if (std::abs(ax.k2) > linearity_max || std::abs(ax.k3) > linearity_max)
			throw out_of_range(base + "k2/k3 are " + fmt(ax.k2) + "/" + fmt(ax.k3) +
					   " (expected |k| <= " + fmt(linearity_max) + ")");
	}
	for (std::size_t i = 0; i < 3; ++i) {
		for (std::size_t j = 0; j < 3; ++j) {
			const double v = cal.cross_axis[i][j];
			const std::string f =
				"cross_axis[" + std::to_string(i) + "][" + std::to_string(j) + "]";
			check_finite(v, f);
			if (i == j && (v < cross_diag_lo || v > cross_diag_hi))
				throw out_of_range(f + " is " + fmt(v) + " (expected " +
						   fmt(cross_diag_lo) + "…" + fmt(cross_diag_hi) + ")");
			if (i != j && std::abs(v) > cross_off_max)
				throw out_of_range(f + " is " + fmt(v) + " (expected |v| <= " +
						   fmt(cross_off_max) + ")");
		}
	}
	const double r = cal.residual_rms.value();
	check_finite(r, "residual_rms_mg");
	if (r < 0.0 || r > residual_max)
		throw out_of_range("residual_rms_mg is " + fmt(r) + " (expected 0…" +
				   fmt(residual_max) + ")");
	for (std::size_t i = 0; i < 3; ++i) {
		const auto &pts = cal.residuals[i];
		const std::string f = std::string("axes.") + axis_names[i] + ".residuals";
		if (!pts.empty() && i >= cal.accel_axes)
			throw out_of_range(f + " given for an axis the part does not have (accel_axes " +
					   std::to_string(cal.accel_axes) + ")");
		if (pts.size() > max_residual_points)
			throw out_of_range(f + " has " + std::to_string(pts.size()) +
					   " points (expected at most " +
					   std::to_string(max_residual_points) + ")");
		for (std::size_t k = 0; k < pts.size(); ++k) {
			const std::string pk = f + "[" + std::to_string(k) + "]";
			const double e = pts[k].expected.value(), v = pts[k].rms.value();
			check_finite(e, pk + ".expected_g");
			check_finite(v, pk + ".rms_mg");
			if (std::abs(e) > offset_max)
				throw out_of_range(pk + ".expected_g is " + fmt(e) +
						   " (expected |v| <= " + fmt(offset_max) + ")");
			if (v < 0.0 || v > residual_max)
				throw out_of_range(pk + ".rms_mg is " + fmt(v) + " (expected 0…" +
						   fmt(residual_max) + ")");
			if (k > 0 && !(e > pts[k - 1].expected.value()))
				throw out_of_range(pk + ".expected_g is " + fmt(e) +
						   " (expected ascending, above " +
						   fmt(pts[k - 1].expected.value()) + ")");
		}
	}
}


ordered_json quadratic_to_json(const quadratic &q)
{
	ordered_json j;
	j["a"] = q.a;
	j["b"] = q.b;
	j["c"] = q.c;
	return j;
}

// Typed access with messages that name the full field path.
class reader {
public:
	[[nodiscard]] static const json &field(const json &obj, const char *key, const std::string &path)
	{
		const auto it = obj.find(key);
		if (it == obj.end())
			throw store_error("incomplete: field '" + path + key + "' is missing");
		return *it;
	}

	[[nodiscard]] static std::string type_error(const std::string &field, const char *expected,
						    const json &v)
	{
		return "incomplete: field '" + field + "' must be " + expected + ", found " +
		       v.type_name();
	}

	[[nodiscard]] static double number(const json &obj, const char *key, const std::string &path)
	{
		const json &v = field(obj, key, path);
		if (!v.is_number())
			throw store_error(type_error(path + key, "a number", v));
		const double d = v.get<double>();
		check_finite(d, path + key);
		return d;
	}

	[[nodiscard]] static std::string string(const json &obj, const char *key, const std::string &path)
	{
		const json &v = field(obj, key, path);
		if (!v.is_string())
			throw store_error(type_error(path + key, "a string", v));
		return v.get<std::string>();
	}

	[[nodiscard]] static const json &object(const json &obj, const char *key, const std::string &path)
	{
		const json &v = field(obj, key, path);
		if (!v.is_object())
			throw store_error(type_error(path + key, "an object", v));
		return v;
	}

	[[nodiscard]] static const json &array(const json &obj, const char *key, const std::string &path)
	{
		const json &v = field(obj, key, path);
		if (!v.is_array())
			throw store_error(type_error(path + key, "an array", v));
		return v;
	}

	template <std::size_t N>
	static void only_known(const json &obj, const std::array<const char *, N> &known,
			       const std::string &path)
	{
		for (const auto &item : obj.items()) {
			const std::string &k = item.key(); // a lambda cannot capture a binding in clang 14
			if (std::none_of(known.begin(), known.end(),
					 [&](const char *name) { return k == name; }))
				throw store_error("unknown field " + tilt::quoted_text(path + k) +
						  " (not part of format version " +
						  std::to_string(calibration_format_version) + ")");
		}
	}

	[[nodiscard]] static std::vector<residual_point> residuals(const json &ax, const std::string &path)
	{
		const json &a = array(ax, "residuals", path);
		std::vector<residual_point> out; // how many: validate(), the file is at most 1 MiB
		for (std::size_t k = 0; k < a.size(); ++k) {
			const std::string p = path + "residuals[" + std::to_string(k) + "].";
			if (!a[k].is_object())
				throw store_error(type_error(p.substr(0, p.size() - 1), "an object", a[k]));
			only_known(a[k], residual_keys, p);
			out.push_back({g_force(number(a[k], "expected_g", p)),
				       milli_g(number(a[k], "rms_mg", p))});
		}
		return out;
	}

	[[nodiscard]] static quadratic quad(const json &obj, const char *key, const std::string &path)
	{
		const json &q = object(obj, key, path);
		const std::string p = path + key + ".";
		only_known(q, quadratic_keys, p);
		return {number(q, "a", p), number(q, "b", p), number(q, "c", p)};
	}
};

std::string byte_hex(char c)
{
	char buf[8];
	std::snprintf(buf, sizeof(buf), "0x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
	return buf;
}

std::string position_text(std::string_view text, std::size_t byte)
{
	std::size_t line = 1, col = 1;
	for (std::size_t k = 0; k < byte && k < text.size(); ++k) {
		if (text[k] == '\n') {
			++line;
			col = 1;
		} else {
			++col;
		}
	}
	return "line " + std::to_string(line) + ", column " + std::to_string(col) + " (byte " +
	       std::to_string(byte) + ")";
}

calibration parse_checked(std::string_view text, const std::optional<part_identity> &part)
{
	if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
		throw store_error("file is empty");
	if (const auto bad = first_invalid_utf8(text))
		throw store_error("not UTF-8 text at " + position_text(text, *bad) + ": " +
				  byte_hex(text[*bad]) +
				  " (a calibration file is JSON, which is UTF-8)");

	json doc;
	try {
		doc = json::parse(text.begin(), text.end());
	} catch (const json::parse_error &e) {
		// nlohmann reports the byte after the one that failed; at or past the end
		// means the text stopped early (a torn or truncated write).
		const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
		const bool truncated = at + 1 >= text.size();
		std::string what = e.what();
		const auto colon = what.find(": ");
		const auto detail = colon == std::string::npos ? what : what.substr(colon + 2);
		throw store_error(std::string(truncated ? "truncated JSON" : "invalid JSON") + " at " +
				  position_text(text, at) + ": " + tilt::escaped_text(detail, 256));
	} catch (const json::out_of_range &e) {
		// A literal like 1e999: valid JSON, but no double holds it.
		const std::string what = e.what();
		const auto bracket = what.find("] ");
		throw store_error("value out of range: " +
				  tilt::escaped_text(bracket == std::string::npos ? what : what.substr(bracket + 2), 256) +
				  " (not a finite number)");
	}
	if (!doc.is_object())
		throw store_error(std::string("not a calibration: the JSON is ") + doc.type_name() +
				  ", expected an object with \"format\": \"" +
				  std::string(calibration_format_tag) + "\"");

	const auto fmt_it = doc.find("format");
	if (fmt_it == doc.end() || !fmt_it->is_string() || *fmt_it != calibration_format_tag)
		throw store_error("wrong format tag: expected \"format\": \"" +
				  std::string(calibration_format_tag) + "\", found " +
				  (fmt_it == doc.end() ? std::string("none") : escaped_text(fmt_it->dump())));

	const json &ver = reader::field(doc, "version", "");
	if (!ver.is_number_integer())
		throw store_error(reader::type_error("version", "an integer", ver));
	const long long version = ver.get<long long>();
	if (version < calibration_format_oldest || version > calibration_format_version)
		throw store_error("unsupported version " + escaped_text(ver.dump()) + " (supported: " +
				  std::to_string(calibration_format_oldest) + "…" +
				  std::to_string(calibration_format_version) + ")");

	const std::string stored = reader::string(doc, "crc32", "");
	json body = doc;
	body.erase("crc32");
	const std::string computed = crc32_hex(body.dump());
	if (stored != computed)
		throw store_error("checksum mismatch: stored crc32 " + tilt::quoted_text(stored) + ", computed " +
				  computed + " (the file was modified or damaged)");

	reader::only_known(doc, top_keys, "");
	calibration cal;
	cal.model = reader::string(doc, "model", "");
	cal.serial = reader::string(doc, "serial", "");
	if (part) {
		const identity_check who = check_part_identity(identity_of(cal), *part);
		if (!who.usable())
			throw store_error("wrong part: " + who.reason);
	}

	const json &axes_n = reader::field(doc, "accel_axes", "");
	if (!axes_n.is_number_integer())
		throw store_error(reader::type_error("accel_axes", "an integer", axes_n));
	const long long n = axes_n.get<long long>();
	if (n != 2 && n != 3)
		throw store_error("value out of range: accel_axes is " + escaped_text(axes_n.dump()) +
				  " (must be 2 or 3)");
	cal.accel_axes = static_cast<unsigned>(n);

	try {
		cal.steps = steps_from_string(reader::string(doc, "steps", ""));
	} catch (const calibration_error &e) {
		throw store_error(std::string("value out of range: steps: ") + e.what());
	}
	cal.reference_temperature = celsius(reader::number(doc, "reference_temperature_c", ""));
	const json &points = reader::array(doc, "temperature_points_c", "");
	for (std::size_t k = 0; k < points.size(); ++k) {
		if (!points[k].is_number())
			throw store_error(reader::type_error("temperature_points_c[" +
								     std::to_string(k) + "]",
							     "a number", points[k]));
		cal.temperature_points.emplace_back(points[k].get<double>());
	}

	const json &axes = reader::object(doc, "axes", "");
	reader::only_known(axes, axis_names, "axes.");
	for (std::size_t i = 0; i < 3; ++i) {
		const json &ax = reader::object(axes, axis_names[i], "axes.");
		const std::string p = std::string("axes.") + axis_names[i] + ".";
		reader::only_known(ax, axis_keys, p);
		cal.axis[i].offset = reader::quad(ax, "offset_g", p);
		cal.axis[i].gain = reader::quad(ax, "gain", p);
		cal.axis[i].k2 = reader::number(ax, "k2", p);
		cal.axis[i].k3 = reader::number(ax, "k3", p);
		if (ax.contains("residuals")) {
			if (version < 2)
				throw store_error("unknown field " + tilt::quoted_text(p + "residuals") +
						  " (not part of format version 1)");
			cal.residuals[i] = reader::residuals(ax, p);
		}
	}

	const json &cross = reader::array(doc, "cross_axis", "");
	if (cross.size() != 3)
		throw store_error("incomplete: field 'cross_axis' must be a 3×3 array, found " +
				  std::to_string(cross.size()) + " rows");
	for (std::size_t i = 0; i < 3; ++i) {
		const std::string row = "cross_axis[" + std::to_string(i) + "]";
		if (!cross[i].is_array() || cross[i].size() != 3)
			throw store_error("incomplete: field '" + row + "' must be an array of 3 numbers");
		for (std::size_t j = 0; j < 3; ++j) {
			if (!cross[i][j].is_number())
				throw store_error(reader::type_error(row + "[" + std::to_string(j) + "]",
								     "a number", cross[i][j]));
			cal.cross_axis[i][j] = cross[i][j].get<double>();
		}
	}
	cal.residual_rms = milli_g(reader::number(doc, "residual_rms_mg", ""));
	cal.created = reader::string(doc, "created", "");

	validate(cal);
	return cal;
}

} // namespace

std::string to_json_text(const calibration &cal)
{
	try {
		validate(cal);
	} catch (const store_error &e) {
		throw store_error(std::string("refusing to store the calibration: ") + e.what());
	}
	ordered_json doc;
	doc["format"] = calibration_format_tag;
	// The oldest version that holds the content: a calibration without residual
	// points is written as version 1 was, byte for byte, so its text, and the
	// offset tracker's fingerprint of it, stay what they were before version 2.
	const bool any_residuals = std::any_of(cal.residuals.begin(), cal.residuals.end(),
					       [](const auto &r) { return !r.empty(); });
	doc["version"] = any_residuals ? calibration_format_version : calibration_format_oldest;
	doc["model"] = cal.model;
	doc["serial"] = cal.serial;
	doc["accel_axes"] = cal.accel_axes;
	doc["steps"] = steps_to_string(cal.steps);
	doc["reference_temperature_c"] = cal.reference_temperature.value();
	ordered_json points = ordered_json::array();
	for (const auto &t : cal.temperature_points)
		points.push_back(t.value());
	doc["temperature_points_c"] = points;
	ordered_json axes;
	for (std::size_t i = 0; i < 3; ++i) {
		ordered_json ax;
		ax["offset_g"] = quadratic_to_json(cal.axis[i].offset);
		ax["gain"] = quadratic_to_json(cal.axis[i].gain);
		ax["k2"] = cal.axis[i].k2;
		ax["k3"] = cal.axis[i].k3;
		if (!cal.residuals[i].empty()) {
			ordered_json pts = ordered_json::array();
			for (const auto &r : cal.residuals[i])
				pts.push_back({{"expected_g", r.expected.value()}, {"rms_mg", r.rms.value()}});
			ax["residuals"] = pts;
		}
		axes[axis_names[i]] = ax;
	}
	doc["axes"] = axes;
	ordered_json cross = ordered_json::array();
	for (const auto &row : cal.cross_axis)
		cross.push_back(ordered_json(row));
	doc["cross_axis"] = cross;
	doc["residual_rms_mg"] = cal.residual_rms.value();
	doc["created"] = cal.created;
	try {
		// The checksum covers the sorted-key form the reader rebuilds, so it does
		// not depend on the order of keys on disk.
		doc["crc32"] = crc32_hex(json::parse(doc.dump()).dump());
		return doc.dump(1, '\t') + "\n";
	} catch (const json::exception &e) {
		throw store_error(std::string("refusing to store the calibration: ") + e.what());
	}
}

calibration from_json_text(std::string_view text, const std::optional<part_identity> &part,
			   std::string_view source)
{
	try {
		return parse_checked(text, part);
	} catch (const store_error &e) {
		throw store_error(std::string(source) + ": " + e.what());
	}
}

void save_calibration(const std::filesystem::path &path, const calibration &cal)
{
	const std::string text = to_json_text(cal);
	try {
		write_file_atomically(path, text, 0644);
	} catch (const not_durable_error &) {
		throw; // in place: the caller must know it was replaced
	} catch (const file_error &e) {
		throw store_error("cannot save calibration to " + path.string() + ": " + e.reason());
	}
}

calibration load_calibration(const std::filesystem::path &path,
			     const std::optional<part_identity> &part)
{
	std::string text;
	try {
		text = read_file(path, max_calibration_bytes);
	} catch (const file_error &e) {
		if (e.code() == ENOENT)
			throw store_error("calibration file " + path.string() +
					  " does not exist (the part is not calibrated)");
		throw store_error("cannot read calibration file " + path.string() + ": " + e.reason());
	}
	return from_json_text(text, part, path.string());
}

calibration load_calibration(const std::filesystem::path &path, const std::string &model,
			     const std::string &serial)
{
	return load_calibration(path, part_identity{model, serial});
}

} // namespace tilt
