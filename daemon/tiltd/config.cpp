// SPDX-License-Identifier: MIT
#include "config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include <INIReader.h>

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
		{"sensor", "dummy_scenario", text(&settings::dummy_scenario, true)},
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

settings resolve_settings(const std::string &ini_text, const overrides &cli,
			  std::vector<std::string> &warnings)
{
	settings s;
	if (!ini_text.empty()) {
		INIReader ini(ini_text.data(), ini_text.size());
		if (ini.ParseError() != 0)
			warnings.push_back("config: syntax error on line " +
					   std::to_string(ini.ParseError()) +
					   ", using the settings before it");
		for (const auto &k : keys()) {
			if (!ini.HasValue(k.section, k.name))
				continue;
			const std::string v = ini.Get(k.section, k.name, "");
			settings trial = s;
			const std::string why = k.set(trial, v);
			if (why.empty())
				s = std::move(trial);
			else
				warnings.push_back("config: [" + std::string(k.section) + "] " + k.name +
						   "=" + v + ": " + why + ", using the default");
		}
	}
	for (const auto &[name, value] : cli) {
		const key *found = nullptr;
		for (const auto &k : keys())
			if (name == std::string(k.section) + "." + k.name)
				found = &k;
		if (!found)
			throw config_error("unknown setting '" + name + "'");
		const std::string why = found->set(s, value);
		if (!why.empty())
			throw config_error("invalid value '" + value + "' for " + name + ": " + why);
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
		std::ifstream in(path);
		if (in) {
			std::ostringstream o;
			o << in.rdbuf();
			text = o.str();
		} else if (errno != ENOENT) {
			warnings.push_back("config: cannot read " + path + ", using the defaults");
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
