// SPDX-License-Identifier: MIT
#include "config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include <ini.h>

#include "config_values.hpp"

#include "tilt/error.hpp"
#include "tilt/message_text.hpp"
#include "tilt/read_file.hpp"
#include "tilt/utf8.hpp"

namespace tilt_mqtt {

std::string reading_topic(const publish_settings &p) { return p.prefix + "/reading"; }
std::string status_topic(const publish_settings &p) { return p.prefix + "/status"; }

std::string topic_prefix_problem(const std::string &prefix)
{
	if (prefix.empty())
		return "must not be empty";
	if (prefix.find('\0') != std::string::npos)
		return "holds a NUL byte";
	if (tilt::first_invalid_utf8(prefix))
		return "is not valid UTF-8";
	if (prefix.find_first_of("+#") != std::string::npos)
		return "holds an MQTT wildcard (+ or #)";
	if (prefix.front() == '/' || prefix.back() == '/')
		return "must neither start nor end with '/'";
	// MQTT strings are at most 65535 bytes; leave room for "/reading".
	if (prefix.size() > 65535 - 16)
		return "is too long for an MQTT topic";
	return {};
}

namespace {

using tilt_config::parse_double;
using tilt_config::parse_unsigned;
using tilt_config::number;

// Applies a value; returns why it was refused, or "".
using setter = std::function<std::string(settings &, const std::string &)>;

struct key {
	const char *section;
	const char *name;
	setter set;
};

template <class Field>
setter integer(Field field, unsigned long lo, unsigned long hi)
{
	return [=](settings &s, const std::string &v) -> std::string {
		const auto u = parse_unsigned(v);
		if (!u)
			return "not a non-negative integer";
		if (*u < lo || *u > hi)
			return "out of range " + std::to_string(lo) + ".." + std::to_string(hi);
		field(s) = static_cast<std::remove_reference_t<decltype(field(s))>>(*u);
		return {};
	};
}

template <class Field>
setter real(Field field, double lo, double hi)
{
	return [=](settings &s, const std::string &v) -> std::string {
		const auto d = parse_double(v);
		if (!d)
			return "not a number";
		if (*d < lo || *d > hi)
			return "out of range " + number(lo) + ".." + number(hi);
		field(s) = *d;
		return {};
	};
}

template <class Field>
setter text(Field field, bool may_be_empty)
{
	return [=](settings &s, const std::string &v) -> std::string {
		if (!may_be_empty && v.empty())
			return "must not be empty";
		if (tilt::first_invalid_utf8(v))
			return "is not valid UTF-8";
		field(s) = v;
		return {};
	};
}

const std::vector<key> &keys()
{
	using S = settings;
	static const std::vector<key> table = {
		{"broker", "host", text([](S &s) -> auto & { return s.broker.host; }, false)},
		{"broker", "port", integer([](S &s) -> auto & { return s.broker.port; }, 1, 65535)},
		{"broker", "client_id", text([](S &s) -> auto & { return s.broker.client_id; }, true)},
		{"broker", "keepalive", integer([](S &s) -> auto & { return s.broker.keepalive; }, 5, 3600)},
		{"broker", "username", text([](S &s) -> auto & { return s.broker.username; }, true)},
		{"broker", "password_file", text([](S &s) -> auto & { return s.broker.password_file; }, true)},
		{"broker", "reconnect_delay",
		 integer([](S &s) -> auto & { return s.broker.reconnect_delay; }, 1, 3600)},
		{"broker", "reconnect_delay_max",
		 integer([](S &s) -> auto & { return s.broker.reconnect_delay_max; }, 1, 3600)},
		{"tls", "cafile", text([](S &s) -> auto & { return s.tls.cafile; }, true)},
		{"tls", "certfile", text([](S &s) -> auto & { return s.tls.certfile; }, true)},
		{"tls", "keyfile", text([](S &s) -> auto & { return s.tls.keyfile; }, true)},
		{"publish", "prefix",
		 [](S &s, const std::string &v) -> std::string {
			 std::string why = topic_prefix_problem(v);
			 if (why.empty())
				 s.publish.prefix = v;
			 return why;
		 }},
		{"publish", "qos", integer([](S &s) -> auto & { return s.publish.qos; }, 0, 2)},
		{"publish", "retain",
		 [](S &s, const std::string &v) -> std::string {
			 if (v == "1" || v == "yes" || v == "true" || v == "on")
				 s.publish.retain = true;
			 else if (v == "0" || v == "no" || v == "false" || v == "off")
				 s.publish.retain = false;
			 else
				 return "not a boolean (yes/no, true/false, 1/0, on/off)";
			 return {};
		 }},
		{"publish", "rate", real([](S &s) -> auto & { return s.publish.rate; }, 0.01, 100.0)},
		{"publish", "deadband", real([](S &s) -> auto & { return s.publish.deadband; }, 0.0, 10.0)},
		{"publish", "temperature_deadband",
		 real([](S &s) -> auto & { return s.publish.temperature_deadband; }, 0.0, 50.0)},
		{"publish", "yaw_rate_deadband",
		 real([](S &s) -> auto & { return s.publish.yaw_rate_deadband; }, 0.0, 100.0)},
	};
	return table;
}

// One parse: the settings so far, the keys seen and the first problem. The
// handler lets no exception into inih (C): it is kept and rethrown after.
struct parse_state {
	settings s;
	std::set<std::string> seen;
	std::string problem;
	std::exception_ptr failure;
};

int on_value(void *user, const char *section, const char *name, const char *value) noexcept
{
	auto &st = *static_cast<parse_state *>(user);
	try {
		const std::string sec = section, nm = name;
		if (!value) {
			st.problem = "syntax error: " + tilt::quoted_text(nm) + " is neither [section] nor key = value";
			return 0;
		}
		if (sec.empty()) {
			st.problem = tilt::quoted_text(nm) + " is outside any section";
			return 0;
		}
		if (!tilt_config::known_section(keys(), sec)) {
			st.problem = "unknown section [" + tilt::escaped_text(sec) + "]";
			return 0;
		}
		const key *k = tilt_config::find_key(keys(), sec, nm);
		if (!k) {
			st.problem = "unknown key " + tilt::quoted_text(nm) + " in [" + sec + "]";
			return 0;
		}
		if (!st.seen.insert(sec + "." + nm).second) {
			st.problem = "[" + sec + "] " + nm + " is given twice";
			return 0;
		}
		const std::string why = k->set(st.s, value);
		if (!why.empty()) {
			st.problem = "[" + sec + "] " + nm + "=" + tilt::escaped_text(value) + ": " + why;
			return 0;
		}
		return 1;
	} catch (...) {
		st.failure = std::current_exception();
		return 0;
	}
}

std::string at_line(int n) { return "config: line " + std::to_string(n) + ": "; }

} // namespace

settings parse_settings(const std::string &ini_text, const std::string &hostname)
{
	if (ini_text.find('\0') != std::string::npos)
		throw config_error("config: the file holds a NUL byte");
	// tiltd.conf's dialect, except that the first problem stops the parse.
	tilt_config::set_inih_dialect(tilt_config::on_problem::stop, max_config_bytes + 2);
	parse_state st;
	const int rc = ini_parse_string(ini_text.c_str(), on_value, &st);
	if (st.failure)
		std::rethrow_exception(st.failure);
	if (rc == -2)
		throw std::bad_alloc();
	if (rc != 0)
		throw config_error(at_line(rc) + (st.problem.empty() ? "syntax error in a section header"
								     : st.problem));
	settings s = std::move(st.s);
	if (s.broker.client_id.empty())
		s.broker.client_id = "tilt-mqtt-" + hostname;
	// MQTT 3.1.1 promises brokers accept ids up to 23 bytes; most take more, and
	// one that does not says so in its CONNACK (logged).
	if (s.publish.prefix.empty()) {
		s.publish.prefix = "tilt/" + hostname;
		if (const std::string why = topic_prefix_problem(s.publish.prefix); !why.empty())
			throw config_error("config: the default [publish] prefix " +
					   tilt::quoted_text(s.publish.prefix) + " " + why + ": set prefix");
	}
	if (s.broker.reconnect_delay_max < s.broker.reconnect_delay)
		throw config_error("config: [broker] reconnect_delay_max=" +
				   std::to_string(s.broker.reconnect_delay_max) + " is below reconnect_delay=" +
				   std::to_string(s.broker.reconnect_delay));
	if (!s.broker.password_file.empty() && s.broker.username.empty())
		throw config_error("config: [broker] password_file is set but username is not");
	if (s.tls.certfile.empty() != s.tls.keyfile.empty())
		throw config_error("config: [tls] certfile and keyfile go together (a client certificate "
				   "and its key)");
	if (!s.tls.enabled() && !s.tls.certfile.empty())
		throw config_error("config: [tls] certfile needs cafile (TLS is on when cafile is set)");
	return s;
}

settings load_settings(const std::string &path, const std::string &hostname)
{
	std::string text;
	try {
		text = tilt::read_file(path, max_config_bytes);
	} catch (const tilt::file_error &e) {
		// The shipped file may be absent (every default applies); one that
		// was asked for by name must be there.
		if (e.code() == ENOENT && path == default_config_path)
			return parse_settings({}, hostname);
		throw config_error(std::string("config: ") + e.what());
	}
	try {
		return parse_settings(text, hostname);
	} catch (const config_error &e) {
		throw config_error(path + ": " + e.what());
	}
}

} // namespace tilt_mqtt
