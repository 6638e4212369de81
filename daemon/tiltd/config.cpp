// SPDX-License-Identifier: MIT
#include "config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include "dummy_scenario.hpp"
#include "tilt/error.hpp"
#include "tilt/message_text.hpp"

namespace tiltd {

namespace {

std::optional<double> parse_double(const std::string &s)
{
	if (s.empty())
		return std::nullopt;
	errno = 0;
	char *end = nullptr;
	const double v = std::strtod(s.c_str(), &end);
	if (errno != 0 || end == s.c_str() || *end != '\0' || !std::isfinite(v))
		return std::nullopt;
	return v;
}

std::optional<unsigned long> parse_unsigned(const std::string &s)
{
	if (s.empty() || s[0] == '-' || s[0] == '+')
		return std::nullopt;
	errno = 0;
	char *end = nullptr;
	const unsigned long v = std::strtoul(s.c_str(), &end, 10);
	if (errno != 0 || end == s.c_str() || *end != '\0')
		return std::nullopt;
	return v;
}

std::optional<bool> parse_bool(const std::string &s)
{
	if (s == "1" || s == "yes" || s == "true" || s == "on")
		return true;
	if (s == "0" || s == "no" || s == "false" || s == "off")
		return false;
	return std::nullopt;
}

std::string number(double v)
{
	std::ostringstream o;
	o << v;
	return o.str();
}

// Applies a value; returns why it was refused, or an empty string.
using setter = std::function<std::string(settings &, const std::string &)>;

struct key {
	const char *section;
	const char *name;
	setter set;
};

setter real(double settings::*field, double lo, double hi)
{
	return [=](settings &s, const std::string &v) -> std::string {
		const auto d = parse_double(v);
		if (!d)
			return "not a number";
		if (*d < lo || *d > hi)
			return "out of range " + number(lo) + ".." + number(hi);
		s.*field = *d;
		return {};
	};
}

template <class T>
setter integer(T settings::*field, unsigned long lo, unsigned long hi)
{
	return [=](settings &s, const std::string &v) -> std::string {
		const auto u = parse_unsigned(v);
		if (!u)
			return "not a non-negative integer";
		if (*u < lo || *u > hi)
			return "out of range " + std::to_string(lo) + ".." + std::to_string(hi);
		s.*field = static_cast<T>(*u);
		return {};
	};
}

setter text(std::string settings::*field, bool may_be_empty)
{
	return [=](settings &s, const std::string &v) -> std::string {
		if (!may_be_empty && v.empty())
			return "must not be empty";
		s.*field = v;
		return {};
	};
}

setter boolean(bool settings::*field)
{
	return [=](settings &s, const std::string &v) -> std::string {
		const auto b = parse_bool(v);
		if (!b)
			return "not a boolean (yes/no, true/false, 1/0, on/off)";
		s.*field = *b;
		return {};
	};
}

const std::vector<key> &keys()
{
	static const std::vector<key> table = {
		{"sensor", "backend",
		 [](settings &s, const std::string &v) -> std::string {
			 if (v == "iio")
				 s.backend = backend_kind::iio;
			 else if (v == "dummy")
				 s.backend = backend_kind::dummy;
			 else if (v == "replay")
				 s.backend = backend_kind::replay;
			 else
				 return "not one of iio, dummy, replay";
			 return {};
		 }},
		{"sensor", "uri", text(&settings::uri, false)},
		{"sensor", "device", text(&settings::device, true)},
		{"sensor", "sample_rate", real(&settings::sample_rate, 0.0, 100000.0)},
		{"sensor", "replay_file", text(&settings::replay_file, true)},
		{"sensor", "replay_paced", boolean(&settings::replay_paced)},
		{"sensor", "dummy_seed", integer(&settings::dummy_seed, 0, 0xffffffffUL)},
		{"sensor", "dummy_scenario",
		 [](settings &s, const std::string &v) -> std::string {
			 // Checked now, so a typo fails the start (or the line of the
			 // file), not the backend later.
			 try {
				 (void)parse_dummy_scenario(v, 1, 0.0);
			 } catch (const tilt::error &e) {
				 return e.what();
			 }
			 s.dummy_scenario = v;
			 return {};
		 }},
		{"output", "publish_rate", real(&settings::publish_rate, 0.1, 1000.0)},
		{"output", "deadband", real(&settings::deadband, 0.0, 10.0)},
		{"output", "averaging", integer(&settings::averaging, 1, 100000)},
		{"calibration", "state_dir", text(&settings::state_dir, false)},
		{"calibration", "capture_timeout", real(&settings::capture_timeout, 1.0, 3600.0)},
		{"alarm", "chip",
		 [](settings &s, const std::string &v) -> std::string {
			 s.alarm.chip = v;
			 return {};
		 }},
		{"alarm", "line",
		 [](settings &s, const std::string &v) -> std::string {
			 s.alarm.line = v;
			 return {};
		 }},
		{"alarm", "angle",
		 [](settings &s, const std::string &v) -> std::string {
			 const auto d = parse_double(v);
			 if (!d)
				 return "not a number";
			 if (*d < 0.0 || *d > 90.0)
				 return "out of range 0..90";
			 s.alarm.angle = *d;
			 return {};
		 }},
		{"alarm", "hysteresis",
		 [](settings &s, const std::string &v) -> std::string {
			 const auto d = parse_double(v);
			 if (!d)
				 return "not a number";
			 if (*d < 0.0 || *d > 45.0)
				 return "out of range 0..45";
			 s.alarm.hysteresis = *d;
			 return {};
		 }},
		{"alarm", "active_low",
		 [](settings &s, const std::string &v) -> std::string {
			 const auto b = parse_bool(v);
			 if (!b)
				 return "not a boolean (yes/no, true/false, 1/0, on/off)";
			 s.alarm.active_low = *b;
			 return {};
		 }},
		{"button", "chip",
		 [](settings &s, const std::string &v) -> std::string {
			 s.button.chip = v;
			 return {};
		 }},
		{"button", "line",
		 [](settings &s, const std::string &v) -> std::string {
			 s.button.line = v;
			 return {};
		 }},
		{"button", "active_low",
		 [](settings &s, const std::string &v) -> std::string {
			 const auto b = parse_bool(v);
			 if (!b)
				 return "not a boolean (yes/no, true/false, 1/0, on/off)";
			 s.button.active_low = *b;
			 return {};
		 }},
		{"button", "samples",
		 [](settings &s, const std::string &v) -> std::string {
			 const auto u = parse_unsigned(v);
			 if (!u)
				 return "not a non-negative integer";
			 if (*u < 16 || *u > 100000)
				 return "out of range 16..100000";
			 s.button.samples = static_cast<unsigned>(*u);
			 return {};
		 }},
		{"button", "debounce_ms",
		 [](settings &s, const std::string &v) -> std::string {
			 const auto u = parse_unsigned(v);
			 if (!u)
				 return "not a non-negative integer";
			 if (*u > 10000)
				 return "out of range 0..10000";
			 s.button.debounce_ms = static_cast<unsigned>(*u);
			 return {};
		 }},
	};
	return table;
}

} // namespace

const std::vector<std::string> &config_keys()
{
	static const std::vector<std::string> names = [] {
		std::vector<std::string> n;
		for (const auto &k : keys())
			n.push_back(std::string(k.section) + "." + k.name);
		return n;
	}();
	return names;
}

namespace {

// One "key = value" of the file, where it was.
struct ini_entry {
	std::size_t line = 0;
	std::string value;
};

std::string trim(std::string_view s)
{
	const auto b = s.find_first_not_of(" \t");
	if (b == std::string_view::npos)
		return {};
	return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

std::string at_line(std::size_t n)
{
	return "config: line " + std::to_string(n) + ": ";
}

const key *find_key(std::string_view section, std::string_view name)
{
	for (const auto &k : keys())
		if (section == k.section && name == k.name)
			return &k;
	return nullptr;
}

bool known_section(std::string_view section)
{
	for (const auto &k : keys())
		if (section == k.section)
			return true;
	return false;
}

// The INI dialect of tiltd.conf: [section], key = value (or key: value), full-line
// comments with # or ;, an inline comment after whitespace and ;. Every problem is
// a warning naming the line, and only that line is lost: an unknown section or
// key (a typo), a repeated key (the later one wins, as in systemd's files), a NUL
// byte, a line that is none of the forms.
std::map<std::string, ini_entry> parse_ini(std::string_view text, std::vector<std::string> &warnings)
{
	std::map<std::string, ini_entry> found; // "section.key"
	std::string section;
	bool section_known = false;
	std::size_t line_no = 0;
	std::size_t start = 0;
	while (start < text.size()) {
		auto end = text.find('\n', start);
		if (end == std::string_view::npos)
			end = text.size();
		std::string_view line = text.substr(start, end - start);
		start = end + 1;
		++line_no;
		if (line_no == 1 && line.starts_with("\xef\xbb\xbf"))
			line.remove_prefix(3); // UTF-8 byte order mark
		if (!line.empty() && line.back() == '\r')
			line.remove_suffix(1);
		if (line.find('\0') != std::string_view::npos) {
			warnings.push_back(at_line(line_no) + "holds a NUL byte, ignoring the line");
			continue;
		}
		std::string l = trim(line);
		if (l.empty() || l.front() == '#' || l.front() == ';')
			continue;
		if (l.front() == '[') {
			const auto close = l.find(']');
			if (close == std::string::npos || !trim(std::string_view(l).substr(close + 1)).empty()) {
				warnings.push_back(at_line(line_no) + "syntax error in section header " +
						   tilt::quoted_text(l) + ", ignoring the line");
				continue;
			}
			section = trim(std::string_view(l).substr(1, close - 1));
			section_known = known_section(section);
			if (!section_known)
				warnings.push_back(at_line(line_no) + "unknown section [" +
						   tilt::escaped_text(section) + "], ignoring its keys");
			continue;
		}
		const auto sep = l.find_first_of("=:");
		if (sep == std::string::npos || sep == 0) {
			warnings.push_back(at_line(line_no) + "syntax error: " + tilt::quoted_text(l) +
					   " is neither [section] nor key = value, ignoring the line");
			continue;
		}
		const std::string name = trim(std::string_view(l).substr(0, sep));
		std::string value = l.substr(sep + 1);
		for (std::size_t i = 0; i < value.size(); ++i)
			if (value[i] == ';' && i > 0 && (value[i - 1] == ' ' || value[i - 1] == '\t')) {
				value.erase(i);
				break;
			}
		value = trim(value);
		if (section.empty()) {
			warnings.push_back(at_line(line_no) + tilt::escaped_text(name) +
					   " outside any section, ignoring it");
			continue;
		}
		if (!section_known)
			continue; // warned once at the section
		if (!find_key(section, name)) {
			warnings.push_back(at_line(line_no) + "unknown key " + tilt::quoted_text(name) +
					   " in [" + section + "], ignoring it");
			continue;
		}
		const std::string full = section + "." + name;
		const auto it = found.find(full);
		if (it != found.end())
			warnings.push_back(at_line(line_no) + "[" + section + "] " + name +
					   " is given again (first on line " +
					   std::to_string(it->second.line) + "), using this one");
		found[full] = {line_no, value};
	}
	return found;
}

} // namespace

settings resolve_settings(const std::string &ini_text, const overrides &cli,
			  std::vector<std::string> &warnings)
{
	settings s;
	const auto found = parse_ini(ini_text, warnings);
	for (const auto &k : keys()) {
		const auto it = found.find(std::string(k.section) + "." + k.name);
		if (it == found.end())
			continue;
		const std::string &v = it->second.value;
		settings trial = s;
		const std::string why = k.set(trial, v);
		if (why.empty())
			s = std::move(trial);
		else
			warnings.push_back(at_line(it->second.line) + "[" + std::string(k.section) +
					   "] " + k.name + "=" + tilt::escaped_text(v) + ": " + why +
					   ", using the default");
	}
	for (const auto &[name, value] : cli) {
		const key *found_key = nullptr;
		for (const auto &k : keys())
			if (name == std::string(k.section) + "." + k.name)
				found_key = &k;
		if (!found_key)
			throw config_error("unknown setting " + tilt::quoted_text(name));
		const std::string why = found_key->set(s, value);
		if (!why.empty())
			throw config_error("invalid value " + tilt::quoted_text(value) + " for " + name + ": " +
					   why);
	}
	if (s.alarm.enabled() && s.alarm.hysteresis >= s.alarm.angle) {
		warnings.push_back("config: alarm hysteresis " + number(s.alarm.hysteresis) +
				   "° is not below the alarm angle " + number(s.alarm.angle) +
				   "°, using " + number(s.alarm.angle / 2.0) + "°");
		s.alarm.hysteresis = s.alarm.angle / 2.0;
	}
	return s;
}

settings load_settings(const std::string &path, const overrides &cli,
		       std::vector<std::string> &warnings)
{
	std::string text;
	if (!path.empty()) {
		std::error_code ec;
		const auto st = std::filesystem::status(path, ec);
		if (ec && ec != std::errc::no_such_file_or_directory)
			throw config_error("config file " + path + ": " + ec.message());
		if (!std::filesystem::exists(st)) {
			// The shipped default may be absent (every default applies); a file
			// that was asked for by name must be there.
			if (path != default_config_path)
				throw config_error("config file " + path + " does not exist");
		} else if (!std::filesystem::is_regular_file(st)) {
			throw config_error("config file " + path + " is not a regular file" +
					   (std::filesystem::is_directory(st) ? " (a directory)" : ""));
		} else if (std::filesystem::file_size(path, ec) > max_config_bytes) {
			throw config_error("config file " + path + " is larger than " +
					   std::to_string(max_config_bytes) + " bytes");
		} else {
			std::ifstream in(path, std::ios::binary);
			std::ostringstream o;
			if (in)
				o << in.rdbuf();
			if (!in || in.bad())
				warnings.push_back("config: cannot read " + path + ", using the defaults");
			else
				text = o.str();
		}
	}
	return resolve_settings(text, cli, warnings);
}

const char *to_string(backend_kind k)
{
	switch (k) {
	case backend_kind::iio:
		return "iio";
	case backend_kind::dummy:
		return "dummy";
	case backend_kind::replay:
		return "replay";
	}
	return "?";
}

} // namespace tiltd
