// SPDX-License-Identifier: MIT
#include "tilt/offset_tracker_store.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilt/atomic_file.hpp"
#include "tilt/crc32.hpp"
#include "tilt/error.hpp"
#include "tilt/message_text.hpp"
#include "tilt/read_file.hpp"
#include "tilt/store.hpp"
#include "tilt/utf8.hpp"

namespace tilt {

namespace {

using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// Plausibility limits: beyond them a value was written by a bug or damaged.
constexpr double t_lo = -60.0, t_hi = 150.0; // °C
constexpr double accel_max = 2.0;             // g: the part's range


std::string quoted(const std::string &s)
{
	return quoted_text(s); // outside text: escaped and cut short
}

const json &field(const json &doc, const char *key)
{
	const auto it = doc.find(key);
	if (it == doc.end())
		throw store_error(std::string("incomplete: field '") + key + "' is missing");
	return *it;
}

std::string string_field(const json &doc, const char *key)
{
	const json &v = field(doc, key);
	if (!v.is_string())
		throw store_error(std::string("incomplete: field '") + key + "' must be a string, found " +
				  v.type_name());
	return v.get<std::string>();
}

std::uint64_t count_field(const json &doc, const char *key)
{
	const json &v = field(doc, key);
	if (!v.is_number_unsigned())
		throw store_error(std::string("incomplete: field '") + key +
				  "' must be a non-negative integer, found " + escaped_text(v.dump()));
	return v.get<std::uint64_t>();
}

stationary_period period_of(const json &row, std::size_t k)
{
	const std::string where = "periods[" + std::to_string(k) + "]";
	if (!row.is_array() || row.size() != 5)
		throw store_error("incomplete: " + where +
				  " must be [t_c, x_g, y_g, z_g, samples], found " + escaped_text(row.dump()));
	for (std::size_t i = 0; i < 4; ++i)
		if (!row[i].is_number() || !std::isfinite(row[i].get<double>()))
			throw store_error("value out of range: " + where + "[" + std::to_string(i) +
					  "] is not a finite number");
	if (!row[4].is_number_unsigned() || row[4].get<std::uint64_t>() == 0)
		throw store_error("value out of range: " + where +
				  "[4] (samples) must be a positive integer");
	stationary_period p;
	p.temperature = celsius(row[0].get<double>());
	if (p.temperature.value() < t_lo || p.temperature.value() > t_hi)
		throw store_error("value out of range: " + where + " temperature " + escaped_text(row[0].dump()) +
				  " °C (expected -60…150)");
	for (std::size_t i = 0; i < 3; ++i) {
		p.accel[i] = g_force(row[i + 1].get<double>());
		if (std::fabs(p.accel[i].value()) > accel_max)
			throw store_error("value out of range: " + where + " acceleration " +
					  escaped_text(row[i + 1].dump()) + " g (beyond the ±2 g range)");
	}
	p.samples = row[4].get<std::uint64_t>();
	return p;
}

} // namespace

std::string calibration_fingerprint(const calibration &cal)
{
	return crc32_hex(to_json_text(cal));
}

tracker_binding binding_for(const std::string &model, const std::string &serial,
			    const calibration &cal)
{
	return {model, serial, cal.accel_axes, calibration_fingerprint(cal)};
}

std::string tracker_to_json_text(const offset_tracker &t, const tracker_binding &b)
{
	ordered_json doc;
	doc["format"] = tracker_format_tag;
	doc["version"] = tracker_format_version;
	doc["model"] = b.model;
	doc["serial"] = b.serial;
	doc["accel_axes"] = b.accel_axes;
	doc["calibration_crc32"] = b.calibration_crc32;
	doc["periods_seen"] = t.periods_seen();
	doc["periods_rejected"] = t.periods_rejected();
	ordered_json rows = ordered_json::array();
	for (const auto &band : t.periods())
		for (const auto &p : band)
			rows.push_back(ordered_json::array({p.temperature.value(), p.accel[0].value(),
							    p.accel[1].value(), p.accel[2].value(),
							    p.samples}));
	doc["periods"] = rows;
	try {
		doc["crc32"] = crc32_hex(json::parse(doc.dump()).dump());
		return doc.dump(1, '\t') + "\n";
	} catch (const json::exception &e) {
		throw store_error(std::string("refusing to store the offset tracker state: ") + e.what());
	}
}

tracker_load_result tracker_from_json_text(std::string_view text, const tracker_binding &expect,
					   offset_tracker &into, std::string_view source)
{
	const auto fail = [&](const std::string &why) {
		return store_error(std::string(source) + ": " + why);
	};
	if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
		throw fail("file is empty");
	if (const auto bad = first_invalid_utf8(text))
		throw fail("not UTF-8 text at byte " + std::to_string(*bad));
	json doc;
	try {
		doc = json::parse(text.begin(), text.end());
	} catch (const json::exception &e) {
		throw fail("invalid or truncated JSON: " + escaped_text(e.what(), 256)); // quotes the text
	}
	try {
		if (!doc.is_object())
			throw store_error(std::string("not an offset tracker state: the JSON is ") +
					  doc.type_name());
		const auto tag = doc.find("format");
		if (tag == doc.end() || !tag->is_string() || *tag != tracker_format_tag)
			throw store_error("wrong format tag: expected \"format\": \"" +
					  std::string(tracker_format_tag) + "\", found " +
					  (tag == doc.end() ? std::string("none") : escaped_text(tag->dump())));
		const json &ver = field(doc, "version");
		if (!ver.is_number_integer() || ver.get<long long>() != tracker_format_version)
			throw store_error("unsupported version " + escaped_text(ver.dump()) + " (supported: " +
					  std::to_string(tracker_format_version) + ")");
		const std::string stored = string_field(doc, "crc32");
		json body = doc;
		body.erase("crc32");
		const std::string computed = crc32_hex(body.dump());
		if (stored != computed)
			throw store_error("checksum mismatch: stored crc32 " + quoted_text(stored) + ", computed " +
					  computed + " (the file was modified or damaged)");
		static const char *const known[] = {"format", "version", "model", "serial",
						    "accel_axes", "calibration_crc32", "periods_seen",
						    "periods_rejected", "periods", "crc32"};
		for (const auto &[k, v] : doc.items()) {
			bool ok = false;
			for (const char *name : known)
				ok = ok || k == name;
			if (!ok)
				throw store_error("unknown field " + quoted_text(k) + " (not part of format version " +
						  std::to_string(tracker_format_version) + ")");
		}
		const std::string model = string_field(doc, "model");
		const std::string serial = string_field(doc, "serial");
		if (model != expect.model || serial != expect.serial)
			throw store_error("wrong part: the state is for model " + quoted(model) +
					  " serial " + quoted(serial) + ", this part is model " +
					  quoted(expect.model) + " serial " + quoted(expect.serial));
		const std::uint64_t axes = count_field(doc, "accel_axes");
		if (axes != expect.accel_axes)
			throw store_error("wrong part: the state is of a " + std::to_string(axes) +
					  "-axis part, this one has " + std::to_string(expect.accel_axes));
		const std::string cal_crc = string_field(doc, "calibration_crc32");
		const std::uint64_t seen = count_field(doc, "periods_seen");
		const std::uint64_t rejected = count_field(doc, "periods_rejected");
		const json &rows = field(doc, "periods");
		if (!rows.is_array())
			throw store_error("incomplete: field 'periods' must be an array");
		std::vector<stationary_period> periods;
		periods.reserve(rows.size());
		for (std::size_t k = 0; k < rows.size(); ++k)
			periods.push_back(period_of(rows[k], k));
		if (rejected > seen || periods.size() > seen)
			throw store_error("value out of range: periods_seen " + std::to_string(seen) +
					  " is below periods_rejected or the periods kept");
		if (cal_crc != expect.calibration_crc32) {
			into.reset();
			return {tracker_load_status::other_calibration, cal_crc};
		}
		into.restore(periods, seen, rejected);
		return {tracker_load_status::loaded, cal_crc};
	} catch (const store_error &e) {
		throw fail(e.what());
	} catch (const json::exception &e) {
		throw fail(std::string("malformed: ") + e.what());
	}
}

void save_tracker_state(const std::filesystem::path &path, const offset_tracker &t,
			const tracker_binding &b)
{
	const std::string text = tracker_to_json_text(t, b);
	try {
		write_file_atomically(path, text, 0644);
	} catch (const not_durable_error &) {
		throw; // in place: the caller must know it was replaced
	} catch (const file_error &e) {
		throw store_error("cannot save the offset tracker state to " + path.string() + ": " +
				  e.reason());
	}
}

tracker_load_result load_tracker_state(const std::filesystem::path &path,
				       const tracker_binding &expect, offset_tracker &into)
{
	std::string text;
	try {
		text = read_file(path, max_tracker_bytes);
	} catch (const file_error &e) {
		if (e.code() == ENOENT) {
			into.reset();
			return {tracker_load_status::missing, {}};
		}
		throw store_error("cannot read the offset tracker state " + path.string() + ": " +
				  e.reason());
	}
	return tracker_from_json_text(text, expect, into, path.string());
}

} // namespace tilt
