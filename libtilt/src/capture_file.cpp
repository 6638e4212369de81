// SPDX-License-Identifier: MIT
#include "tilt/capture_file.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <istream>
#include <ostream>
#include <string_view>

#include "tilt/error.hpp"
#include "tilt/message_text.hpp"

namespace tilt {

namespace {

struct column_spec {
	const char *quantity; // name without the unit
	const char *unit;
	const char *what;     // for messages
	bool optional;        // may be empty in every row
};

// In capture_reader::column order.
constexpr std::array<column_spec, 6> columns{{
	{"time", "s", "time in s", false},
	{"accel_x", "g", "acceleration in g", false},
	{"accel_y", "g", "acceleration in g", false},
	{"accel_z", "g", "acceleration in g", true},
	{"anglvel_z", "dps", "angular rate in °/s", true},
	{"temp", "c", "temperature in °C", true},
}};

std::string full_name(const column_spec &c)
{
	return std::string(c.quantity) + "_" + c.unit;
}

std::string_view trim(std::string_view s)
{
	const auto b = s.find_first_not_of(" \t");
	if (b == std::string_view::npos)
		return {};
	const auto e = s.find_last_not_of(" \t");
	return s.substr(b, e - b + 1);
}

enum class number_status { ok, empty, garbage, not_finite };

number_status parse_number(std::string_view s, double &out)
{
	s = trim(s);
	if (s.empty())
		return number_status::empty;
	if (s.front() == '+')
		s.remove_prefix(1); // from_chars takes no '+'; people write one
	const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
	if (r.ec == std::errc::result_out_of_range)
		return number_status::not_finite;
	if (r.ec != std::errc() || r.ptr != s.data() + s.size())
		return number_status::garbage;
	if (!std::isfinite(out))
		return number_status::not_finite;
	return number_status::ok;
}

// Split at commas into at most N views; returns the number of fields found.
template <std::size_t N>
std::size_t split(std::string_view line, std::array<std::string_view, N> &out)
{
	std::size_t n = 0;
	std::size_t start = 0;
	for (;;) {
		const auto comma = line.find(',', start);
		const auto piece = line.substr(start, comma == std::string_view::npos
							      ? std::string_view::npos
							      : comma - start);
		if (n < N)
			out[n] = piece;
		++n;
		if (comma == std::string_view::npos)
			return n;
		start = comma + 1;
	}
}

void strip_cr(std::string &line)
{
	if (!line.empty() && line.back() == '\r')
		line.pop_back();
}

} // namespace

// ---------------------------------------------------------------- writer

namespace {

std::unique_ptr<atomic_file> create_capture(const std::filesystem::path &path)
{
	try {
		return std::make_unique<atomic_file>(path);
	} catch (const file_error &e) {
		throw csv_error(path.string() + ": cannot create capture file: " + e.reason());
	}
}

} // namespace

capture_writer::capture_writer(const std::filesystem::path &path, const capture_metadata &meta,
			       unsigned accel_axes, bool has_gyro, bool has_temperature)
	: file_(create_capture(path)), out_(&file_->stream()), name_(path.string()),
	  accel_axes_(accel_axes), has_gyro_(has_gyro), has_temperature_(has_temperature)
{
	start(meta);
}

capture_writer::capture_writer(std::ostream &out, const capture_metadata &meta,
			       unsigned accel_axes, bool has_gyro, bool has_temperature)
	: out_(&out), name_("<stream>"), accel_axes_(accel_axes), has_gyro_(has_gyro),
	  has_temperature_(has_temperature)
{
	start(meta);
}

void capture_writer::start(const capture_metadata &meta)
{
	auto &o = *out_;
	if (!meta.model.empty())
		o << "# model=" << meta.model << '\n';
	if (!meta.serial.empty())
		o << "# serial=" << meta.serial << '\n';
	if (!meta.position.empty())
		o << "# position=" << meta.position << '\n';
	if (meta.rate_hz > 0.0) {
		char buf[32];
		const auto r = std::to_chars(buf, buf + sizeof(buf), meta.rate_hz);
		o << "# rate_hz=" << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)) << '\n';
	}
	for (const auto &[k, v] : meta.extra)
		o << "# " << k << '=' << v << '\n';
	o << capture_header << '\n';
}

void capture_writer::write(const sample &s)
{
	char buf[256];
	char *p = buf;
	char *const end = buf + sizeof(buf);
	// Time from the integer nanoseconds: exact, and the reader's rounding of the
	// decimal back to nanoseconds is exact too.
	const std::int64_t ns = s.time.count();
	const std::uint64_t mag = ns < 0 ? 0 - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
	p += std::snprintf(p, static_cast<std::size_t>(end - p), "%s%llu.%09llu", ns < 0 ? "-" : "",
			   static_cast<unsigned long long>(mag / 1000000000u),
			   static_cast<unsigned long long>(mag % 1000000000u));
	auto field = [&](bool present, double v) {
		*p++ = ',';
		if (present)
			p = std::to_chars(p, end, v).ptr;
	};
	field(true, s.accel[axis_x].value());
	field(true, s.accel[axis_y].value());
	field(accel_axes_ >= 3, s.accel[axis_z].value());
	field(has_gyro_, s.yaw_rate.value());
	field(has_temperature_, s.temperature.value());
	*p++ = '\n';
	out_->write(buf, p - buf);
}

void capture_writer::close()
{
	out_->flush();
	if (file_) {
		try {
			file_->commit();
		} catch (const file_error &e) {
			throw csv_error(name_ + ": writing the capture failed: " + e.reason());
		}
		return;
	}
	if (!*out_)
		throw csv_error(name_ + ": writing the capture failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------- reader

capture_reader::capture_reader(const std::filesystem::path &path)
	: file_(path), in_(&file_), name_(path.string())
{
	if (!file_)
		throw csv_error(name_ + ": cannot open capture file: " + std::strerror(errno));
	read_header();
}

capture_reader::capture_reader(std::istream &in, std::string name) : in_(&in), name_(std::move(name))
{
	read_header();
}

void capture_reader::fail(std::size_t col, const std::string &what) const
{
	std::string msg = name_ + ":" + std::to_string(line_no_) + ": ";
	if (col < column_count)
		msg += "column " + std::to_string(field_of_[col] + 1) + " (" + full_name(columns[col]) + "): ";
	throw csv_error(msg + what);
}

void capture_reader::read_header()
{
	const std::string expected = std::string("expected the header '") + capture_header + "'";
	for (;;) {
		if (!std::getline(*in_, line_)) {
			if (line_no_ == 0)
				throw csv_error(name_ + ": file is empty; " + expected);
			throw csv_error(name_ + ":" + std::to_string(line_no_) +
					": missing header: the file ends before it; " + expected);
		}
		++line_no_;
		strip_cr(line_);
		const std::string_view l = trim(line_);
		if (l.empty())
			continue;
		if (l.front() != '#')
			break;
		const std::string_view body = trim(l.substr(1));
		const auto eq = body.find('=');
		if (eq == std::string_view::npos)
			continue; // free text
		const std::string key(trim(body.substr(0, eq)));
		const std::string value(trim(body.substr(eq + 1)));
		if (key == "model") {
			meta_.model = value;
		} else if (key == "serial") {
			meta_.serial = value;
		} else if (key == "position") {
			meta_.position = value;
		} else if (key == "rate_hz") {
			if (parse_number(value, meta_.rate_hz) != number_status::ok || meta_.rate_hz <= 0.0)
				throw csv_error(name_ + ":" + std::to_string(line_no_) +
						": rate_hz: expected a positive number of Hz, got " +
						tilt::quoted_text(value));
		} else {
			meta_.extra.emplace_back(key, value);
		}
	}

	std::array<std::string_view, 16> names{};
	const std::size_t n = split(line_, names);
	double dummy = 0.0;
	if (parse_number(names[0], dummy) != number_status::empty &&
	    parse_number(names[0], dummy) != number_status::garbage)
		throw csv_error(name_ + ":" + std::to_string(line_no_) +
				": missing header: this line holds data; " + expected);
	std::array<bool, column_count> seen{};
	for (std::size_t f = 0; f < n; ++f) {
		const std::string_view name = f < names.size() ? trim(names[f]) : std::string_view("?");
		const std::string where = name_ + ":" + std::to_string(line_no_) + ": column " +
					  std::to_string(f + 1) + " (" + tilt::quoted_text(name) + "): ";
		bool matched = false;
		for (std::size_t c = 0; c < column_count; ++c) {
			const std::string full = full_name(columns[c]);
			const std::string prefix = std::string(columns[c].quantity) + "_";
			if (name == full) {
				if (seen[c])
					throw csv_error(where + "duplicated column (first is column " +
							std::to_string(field_of_[c] + 1) + ")");
				seen[c] = true;
				field_of_[c] = f;
				matched = true;
				break;
			}
			if (name.starts_with(prefix) && name.find('_', prefix.size()) == std::string_view::npos)
				throw csv_error(where + "wrong unit " +
						tilt::quoted_text(name.substr(prefix.size())) + ", expected " +
						full + " (" + columns[c].what + ")");
		}
		if (!matched)
			throw csv_error(where + "unknown column; " + expected);
	}
	for (std::size_t c = 0; c < column_count; ++c)
		if (!seen[c])
			throw csv_error(name_ + ":" + std::to_string(line_no_) + ": missing column '" +
					full_name(columns[c]) + "'; " + expected);
}

bool capture_reader::next(sample &s)
{
	for (;;) {
		if (!std::getline(*in_, line_))
			return false;
		++line_no_;
		strip_cr(line_);
		if (!trim(line_).empty())
			break;
	}
	return read_row(s);
}

bool capture_reader::read_row(sample &s)
{
	if (trim(line_).front() == '#')
		fail(column_count, "comment after the header; comments and metadata must come first");
	std::array<std::string_view, column_count> fields{};
	const std::size_t n = split(line_, fields);
	if (n != column_count)
		fail(column_count, std::to_string(n) + " fields, expected " +
					   std::to_string(column_count) + " as in the header");

	std::array<double, column_count> v{};
	std::array<bool, column_count> present{};
	for (std::size_t c = 0; c < column_count; ++c) {
		const std::string_view text = fields[field_of_[c]];
		switch (parse_number(text, v[c])) {
		case number_status::ok:
			present[c] = true;
			break;
		case number_status::empty:
			if (!columns[c].optional)
				fail(c, std::string("expected a number (") + columns[c].what +
						"), got an empty field");
			break;
		case number_status::garbage:
			fail(c, std::string("expected a number (") + columns[c].what + "), got " +
					tilt::quoted_text(trim(text)));
		case number_status::not_finite:
			fail(c, tilt::quoted_text(trim(text)) + " is not a finite number");
		}
	}

	// The first row decides which optional columns the file carries.
	std::array<bool, column_count> expected{true, true, true, accel_axes_ == 3, has_gyro_,
						has_temperature_};
	if (rows_ == 0) {
		accel_axes_ = present[c_az] ? 3 : 2;
		has_gyro_ = present[c_gyro];
		has_temperature_ = present[c_temp];
		if (present[c_az] && meta_.model == "adxc1500")
			fail(c_az, "given, but the file's model=adxc1500 has a 2-axis accelerometer");
	} else {
		for (std::size_t c = c_az; c < column_count; ++c)
			if (present[c] != expected[c])
				fail(c, present[c] ? "present here but empty in the first row: "
						     "a column is given in every row or in none"
						   : "empty here but present in the first row: "
						     "a column is given in every row or in none");
	}

	const double ns = std::round(v[c_time] * 1e9);
	if (std::abs(ns) > 9.2e18)
		fail(c_time, "time out of range");
	const auto t = static_cast<std::int64_t>(ns);
	if (rows_ > 0 && t <= last_time_ns_) {
		char buf[96];
		std::snprintf(buf, sizeof(buf), "time %.9f s is not after the previous row's %.9f s",
			      static_cast<double>(t) * 1e-9, static_cast<double>(last_time_ns_) * 1e-9);
		fail(c_time, std::string(buf) + " (time must rise strictly)");
	}
	last_time_ns_ = t;
	++rows_;

	s.time = std::chrono::nanoseconds(t);
	s.accel_axes = accel_axes_;
	s.accel = {g_force(v[c_ax]), g_force(v[c_ay]), g_force(present[c_az] ? v[c_az] : 0.0)};
	s.yaw_rate = deg_per_s(present[c_gyro] ? v[c_gyro] : 0.0);
	s.temperature = celsius(present[c_temp] ? v[c_temp] : 25.0);
	return true;
}

std::vector<sample> read_capture(const std::filesystem::path &path, capture_metadata *meta)
{
	capture_reader r(path);
	std::vector<sample> out;
	sample s;
	while (r.next(s))
		out.push_back(s);
	if (meta)
		*meta = r.metadata();
	return out;
}

} // namespace tilt
