// SPDX-License-Identifier: MIT
#include "config.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <optional>
#include <sstream>
#include <string_view>

#include <ini.h>
#include <sys/stat.h>

#include "config_values.hpp"
#include "dummy_scenario.hpp"
#include "tilt/error.hpp"
#include "tilt/message_text.hpp"

namespace tiltd {

namespace {

using tilt_config::parse_double;
using tilt_config::parse_unsigned;
using tilt_config::number;

std::optional<bool> parse_bool(const std::string &s)
{
	if (s == "1" || s == "yes" || s == "true" || s == "on")
		return true;
	if (s == "0" || s == "no" || s == "false" || s == "off")
		return false;
	return std::nullopt;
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
		{"calibration", "offset_tracking", boolean(&settings::offset_tracking)},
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

std::string at_line(std::size_t n)
{
	return "config: line " + std::to_string(n) + ": ";
}

std::string_view trim(std::string_view s)
{
	const auto b = s.find_first_not_of(" \t\r");
	if (b == std::string_view::npos)
		return {};
	return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// A line longer than this is refused unread (a whole file is at most
// max_config_bytes); inih's line buffer may grow to twice that.
constexpr std::size_t max_line_bytes = max_config_bytes;

// The INI dialect (config_values.hpp) with a warning per problem line. Lines of
// any length up to max_line_bytes reach our reader, which names the line, since
// inih's handler gets no line number in Debian's build.
// State shared by the reader and the handler of one parse. Neither lets an
// exception into inih (C): the first one is kept and rethrown after the parse.
struct ini_parse_state {
	std::string_view text;
	std::vector<std::string> &warnings;
	std::size_t pos = 0;
	std::size_t line = 0;     // of the text inih is reading
	bool mid_line = false;    // inih asked for the rest of a long line
	std::vector<std::size_t> line_starts;
	std::map<std::string, ini_entry> found; // "section.key"
	std::string section;      // as inih last gave it
	bool section_known = false;
	std::exception_ptr failure;

	ini_parse_state(std::string_view t, std::vector<std::string> &w) : text(t), warnings(w) {}

	[[nodiscard]] std::string_view text_of_line(std::size_t n) const
	{
		const std::size_t b = line_starts.at(n - 1);
		const std::size_t e = text.find('\n', b);
		return text.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
	}

	// Where the header of `raw` (inih's section name, untrimmed) is: the last
	// line up to this one that begins with it.
	[[nodiscard]] std::size_t header_line(const std::string &raw) const
	{
		const std::string header = "[" + raw;
		for (std::size_t n = line; n >= 1; --n) {
			const std::string_view l = text_of_line(n);
			const auto b = l.find_first_not_of(" \t");
			if (b != std::string_view::npos && l.substr(b).starts_with(header))
				return n;
		}
		return line;
	}
};

// fgets-style: hands inih one line (or, when its buffer is short, the next part
// of one). The pre-scan inih cannot do itself happens here, on each line as it
// starts: a NUL byte would end the line for inih unseen, and a line over
// max_line_bytes would be split by it; either is warned about, naming the line,
// and passed on as an empty line so only that line is lost.
char *read_ini_line(char *buf, int size, void *stream) noexcept
{
	auto &st = *static_cast<ini_parse_state *>(stream);
	if (st.failure || size < 2 || st.pos >= st.text.size())
		return nullptr;
	try {
		const auto eol = st.text.find('\n', st.pos);
		const std::size_t end = eol == std::string_view::npos ? st.text.size() : eol + 1;
		if (!st.mid_line) {
			++st.line;
			st.line_starts.push_back(st.pos);
			const std::string_view l = st.text.substr(st.pos, end - st.pos);
			const char *why = nullptr;
			if (l.find('\0') != std::string_view::npos)
				why = "holds a NUL byte";
			else if (l.size() > max_line_bytes)
				why = "is longer than the file may be";
			if (why) {
				st.warnings.push_back(at_line(st.line) + why + ", ignoring the line");
				st.pos = end;
				buf[0] = '\n';
				buf[1] = '\0';
				return buf;
			}
		}
		const std::size_t n = std::min(end - st.pos, static_cast<std::size_t>(size) - 1);
		std::memcpy(buf, st.text.data() + st.pos, n);
		buf[n] = '\0';
		st.pos += n;
		st.mid_line = buf[n - 1] != '\n';
		return buf;
	} catch (...) {
		st.failure = std::current_exception();
		return nullptr;
	}
}

// Every problem is a warning naming the line, and only that line is lost: an
// unknown section or key (a typo), a repeated key (the later one wins, as in
// systemd's files), a key before any section, a line that is no key = value.
int on_ini_value(void *user, const char *section, const char *name, const char *value) noexcept
{
	auto &st = *static_cast<ini_parse_state *>(user);
	if (st.failure)
		return 1;
	try {
		const std::size_t line_no = st.line;
		if (!value) {
			st.warnings.push_back(at_line(line_no) + "syntax error: " +
					      tilt::quoted_text(std::string(trim(st.text_of_line(line_no)))) +
					      " is neither [section] nor key = value, ignoring the line");
			return 1;
		}
		if (section != st.section) {
			st.section = section;
			st.section_known = tilt_config::known_section(keys(), trim(st.section));
			if (!st.section.empty() && !st.section_known)
				st.warnings.push_back(at_line(st.header_line(st.section)) + "unknown section [" +
						      tilt::escaped_text(std::string(trim(st.section))) +
						      "], ignoring its keys");
		}
		if (st.section.empty()) {
			st.warnings.push_back(at_line(line_no) + tilt::escaped_text(name) +
					      " outside any section, ignoring it");
			return 1;
		}
		if (!st.section_known)
			return 1; // warned once at the section
		const std::string sec(trim(st.section));
		if (!tilt_config::find_key(keys(), sec, name)) {
			st.warnings.push_back(at_line(line_no) + "unknown key " + tilt::quoted_text(name) +
					      " in [" + sec + "], ignoring it");
			return 1;
		}
		const std::string full = sec + "." + name;
		const auto it = st.found.find(full);
		if (it != st.found.end())
			st.warnings.push_back(at_line(line_no) + "[" + sec + "] " + name +
					      " is given again (first on line " +
					      std::to_string(it->second.line) + "), using this one");
		st.found[full] = {line_no, value};
	} catch (...) {
		st.failure = std::current_exception();
	}
	return 1; // our own warnings say it all; inih's error is only a bad [section]
}

std::map<std::string, ini_entry> parse_ini(std::string_view text, std::vector<std::string> &warnings)
{
	tilt_config::set_inih_dialect(tilt_config::on_problem::continue_parse, 2 * max_line_bytes + 3);
	ini_parse_state st(text, warnings);
	const int rc = ini_parse_stream(read_ini_line, &st, on_ini_value, &st);
	if (st.failure)
		std::rethrow_exception(st.failure);
	if (rc == -2)
		throw std::bad_alloc();
	// The handler accepts every key, so inih's error (the first only) is a
	// section header without its ']'. inih hands no more value-less lines after
	// it, so those go unnamed.
	if (rc > 0)
		warnings.push_back(at_line(static_cast<std::size_t>(rc)) +
				   "syntax error in section header " +
				   tilt::quoted_text(std::string(trim(st.text_of_line(static_cast<std::size_t>(rc))))) +
				   ", ignoring the line");
	return std::move(st.found);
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

namespace {

// True for the null device itself (under any name): a character device with
// /dev/null's device number. Other devices stay refused.
bool is_null_device(const std::string &path)
{
	struct stat st {};
	struct stat null {};
	return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode) &&
	       ::stat("/dev/null", &null) == 0 && S_ISCHR(null.st_mode) && st.st_rdev == null.st_rdev;
}

} // namespace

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
		} else if (is_null_device(path)) {
			// --config=/dev/null: no file, every default applies.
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
