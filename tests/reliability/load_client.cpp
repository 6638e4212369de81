// SPDX-License-Identifier: MIT
// The load generator of tests/reliability/load_test.sh: many D-Bus clients of
// tiltd in one process, one sd_bus connection each, all on one sd_event loop,
// so the load itself costs little CPU on a 2-core host (60 Python processes
// would compete with tiltd for it).
//
//   subscribers  each matches org.tiltd.Tilt1's PropertiesChanged and counts
//                the signals, with the span of sample time (Timestamp) they carry
//   callers      each calls GetSnapshot at a fixed rate, one call in flight at
//                most (a tick that finds its call unanswered is skipped, so a
//                slow tiltd is not buried under a backlog)
//   slow client  joins later, matches every signal, sends calls and never reads
//                its socket again
//
// It also samples tiltd's CPU time (/proc/PID/task/*/schedstat) and memory
// (VmRSS, VmHWM, RssAnon of /proc/PID/status) at the start of the load, a third
// of the way, the middle and the end. It asserts
// nothing: it prints one JSON document with every count on stdout, and the
// test judges it. Times are CLOCK_MONOTONIC seconds, the clock the test's
// NOTIFY_SOCKET listener stamps with, so both timelines line up.
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <dirent.h>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <sys/ioctl.h>

#include <systemd/sd-bus.h>
#include <systemd/sd-event.h>

namespace {

constexpr const char *service = "org.tiltd.Tilt1";
constexpr const char *object = "/org/tiltd/Tilt1";
constexpr const char *main_interface = "org.tiltd.Tilt1";

struct bus_unref {
	void operator()(sd_bus *b) const { sd_bus_flush_close_unref(b); }
};
struct slot_unref {
	void operator()(sd_bus_slot *s) const { sd_bus_slot_unref(s); }
};
struct source_unref {
	void operator()(sd_event_source *s) const { sd_event_source_disable_unref(s); }
};
struct event_unref {
	void operator()(sd_event *e) const { sd_event_unref(e); }
};
using bus_ptr = std::unique_ptr<sd_bus, bus_unref>;
using slot_ptr = std::unique_ptr<sd_bus_slot, slot_unref>;
using source_ptr = std::unique_ptr<sd_event_source, source_unref>;
using event_ptr = std::unique_ptr<sd_event, event_unref>;

double mono_s()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::uint64_t usec(double s) { return static_cast<std::uint64_t>(s * 1e6); }

void die(const char *what, int r)
{
	std::fprintf(stderr, "load_client: %s: %s\n", what, std::strerror(r < 0 ? -r : r));
	std::exit(1);
}

bus_ptr connect(const std::string &address, const char *name)
{
	sd_bus *b = nullptr;
	int r = sd_bus_new(&b);
	if (r < 0)
		die("sd_bus_new", r);
	bus_ptr bus(b);
	sd_bus_set_description(b, name);
	if ((r = sd_bus_set_address(b, address.c_str())) < 0)
		die("sd_bus_set_address", r);
	if ((r = sd_bus_set_bus_client(b, 1)) < 0)
		die("sd_bus_set_bus_client", r);
	if ((r = sd_bus_start(b)) < 0)
		die("sd_bus_start", r);
	return bus;
}

// Skips one {sv} entry's value after its key was read.
int skip_variant(sd_bus_message *m) { return sd_bus_message_skip(m, "v"); }

// What a GetSnapshot reply or a PropertiesChanged dictionary says about the
// keys the test looks at. Reads a{sv} at the message's current position.
struct dict_seen {
	bool has_timestamp = false;
	std::uint64_t timestamp = 0;
	bool has_dropped = false;
	std::uint64_t dropped = 0;
	bool has_state = false;
	std::string state;
	bool has_pitch = false;
	double pitch = 0.0;
};

int read_dict(sd_bus_message *m, dict_seen &out)
{
	int r = sd_bus_message_enter_container(m, 'a', "{sv}");
	if (r < 0)
		return r;
	while ((r = sd_bus_message_enter_container(m, 'e', "sv")) > 0) {
		const char *key = nullptr;
		if ((r = sd_bus_message_read_basic(m, 's', &key)) < 0)
			return r;
		const std::string_view k(key);
		if (k == "Timestamp") {
			out.has_timestamp = true;
			r = sd_bus_message_read(m, "v", "t", &out.timestamp);
		} else if (k == "SamplesDropped") {
			out.has_dropped = true;
			r = sd_bus_message_read(m, "v", "t", &out.dropped);
		} else if (k == "SensorState") {
			const char *s = nullptr;
			r = sd_bus_message_read(m, "v", "s", &s);
			if (r >= 0) {
				out.has_state = true;
				out.state = s;
			}
		} else if (k == "Pitch") {
			out.has_pitch = true;
			r = sd_bus_message_read(m, "v", "d", &out.pitch);
		} else {
			r = skip_variant(m);
		}
		if (r < 0)
			return r;
		if ((r = sd_bus_message_exit_container(m)) < 0)
			return r;
	}
	if (r < 0)
		return r;
	return sd_bus_message_exit_container(m);
}

struct options {
	std::string address;
	int tiltd_pid = 0;
	unsigned subscribers = 50;
	unsigned callers = 10;
	double call_rate = 100.0;
	double duration = 30.0;
	double slow_at = 5.0; // < 0: no slow client
	unsigned slow_calls = 256;
};

struct proc_sample {
	std::string mark;
	double t = 0.0;
	std::uint64_t cpu_ns = 0;
	long rss_kb = -1, hwm_kb = -1, anon_kb = -1;
};

long status_kb(const std::string &status, const char *key)
{
	const auto at = status.find(key);
	if (at == std::string::npos)
		return -1;
	return std::strtol(status.c_str() + at + std::strlen(key), nullptr, 10);
}

proc_sample sample_proc(int pid, const std::string &mark, double t0)
{
	proc_sample s;
	s.mark = mark;
	s.t = mono_s() - t0;
	const std::string dir = "/proc/" + std::to_string(pid);
	// Every thread's time on CPU, in ns (the first field of schedstat).
	if (DIR *d = opendir((dir + "/task").c_str())) {
		while (const dirent *e = readdir(d)) {
			if (e->d_name[0] == '.')
				continue;
			std::ifstream in(dir + "/task/" + e->d_name + "/schedstat");
			std::uint64_t ns = 0;
			if (in >> ns)
				s.cpu_ns += ns;
		}
		closedir(d);
	}
	std::ifstream in(dir + "/status");
	std::stringstream text;
	text << in.rdbuf();
	const std::string status = text.str();
	s.rss_kb = status_kb(status, "VmRSS:");
	s.hwm_kb = status_kb(status, "VmHWM:");
	s.anon_kb = status_kb(status, "RssAnon:");
	return s;
}

struct load;

struct subscriber {
	load *l = nullptr;
	unsigned id = 0;
	bus_ptr bus;
	slot_ptr match;
	double match_sent = 0.0;
	bool installed = false;
	std::uint64_t main_signals = 0, other_signals = 0, after_slow = 0;
	std::uint64_t first_ts = 0, last_ts = 0;
	std::uint64_t max_dropped = 0;
	double last_recv = 0.0, max_gap = 0.0;
	int error = 0;
};

struct caller {
	load *l = nullptr;
	unsigned id = 0;
	bus_ptr bus;
	slot_ptr call;
	source_ptr timer;
	std::uint64_t next_us = 0;
	bool in_flight = false;
	double sent_at = 0.0;
	std::uint64_t sent = 0, answered = 0, errors = 0, skipped = 0, after_slow = 0;
	std::uint64_t max_dropped = 0, not_running = 0, no_pitch = 0;
	double max_latency = 0.0;
	std::string first_error;
	std::string first_bad; // the first snapshot not running with a Pitch: when, what
};

struct load {
	options o;
	event_ptr event;
	std::vector<std::unique_ptr<subscriber>> subs;
	std::vector<std::unique_ptr<caller>> callers;
	bus_ptr slow;
	double t0 = 0.0;
	bool running = false;
	double slow_joined = -1.0;
	std::uint64_t slow_sent = 0;
	std::vector<proc_sample> samples;
	std::vector<source_ptr> timers;
	[[nodiscard]] double now() const { return mono_s() - t0; }
	[[nodiscard]] bool after_slow(double t) const { return slow_joined >= 0.0 && t >= slow_joined + 1.0; }
};

int on_signal(sd_bus_message *m, void *u, sd_bus_error *) noexcept
{
	auto &s = *static_cast<subscriber *>(u);
	const char *interface = nullptr;
	if (sd_bus_message_read_basic(m, 's', &interface) < 0) {
		s.error = EBADMSG;
		return 0;
	}
	if (std::string_view(interface) != main_interface) {
		++s.other_signals;
		return 0;
	}
	const double t = s.l->now();
	++s.main_signals;
	if (s.l->running && s.last_recv > 0.0 && t - s.last_recv > s.max_gap)
		s.max_gap = t - s.last_recv;
	s.last_recv = t;
	if (s.l->after_slow(t))
		++s.after_slow;
	dict_seen d;
	if (read_dict(m, d) < 0) {
		s.error = EBADMSG;
		return 0;
	}
	if (d.has_timestamp && d.timestamp != 0) {
		if (s.first_ts == 0)
			s.first_ts = d.timestamp;
		s.last_ts = d.timestamp;
	}
	if (d.has_dropped && d.dropped > s.max_dropped)
		s.max_dropped = d.dropped;
	return 0;
}

int on_installed(sd_bus_message *m, void *u, sd_bus_error *) noexcept
{
	auto &s = *static_cast<subscriber *>(u);
	if (sd_bus_message_is_method_error(m, nullptr))
		s.error = EACCES;
	else
		s.installed = true;
	return 0;
}

int on_reply(sd_bus_message *m, void *u, sd_bus_error *) noexcept
{
	auto &c = *static_cast<caller *>(u);
	c.in_flight = false;
	c.call.reset();
	const double t = c.l->now();
	if (t - c.sent_at > c.max_latency)
		c.max_latency = t - c.sent_at;
	if (const sd_bus_error *e = sd_bus_message_get_error(m)) {
		++c.errors;
		if (c.first_error.empty())
			c.first_error = std::string(e->name ? e->name : "?") + ": " + (e->message ? e->message : "");
		return 0;
	}
	dict_seen d;
	if (read_dict(m, d) < 0) {
		++c.errors;
		if (c.first_error.empty())
			c.first_error = "unreadable snapshot";
		return 0;
	}
	++c.answered;
	if (c.l->after_slow(t))
		++c.after_slow;
	if (d.has_dropped && d.dropped > c.max_dropped)
		c.max_dropped = d.dropped;
	const bool running = d.has_state && d.state == "running";
	const bool pitch = d.has_pitch && std::isfinite(d.pitch);
	if (!running)
		++c.not_running;
	if (!pitch)
		++c.no_pitch;
	if ((!running || !pitch) && c.first_bad.empty()) {
		char what[160];
		std::snprintf(what, sizeof(what), "at %.3f s: SensorState '%s', Pitch %s%g", t,
			      d.has_state ? d.state.c_str() : "(none)", d.has_pitch ? "" : "(none) ",
			      d.has_pitch ? d.pitch : 0.0);
		c.first_bad = what;
	}
	return 0;
}

int on_tick(sd_event_source *src, uint64_t, void *u) noexcept
{
	auto &c = *static_cast<caller *>(u);
	const auto period = static_cast<std::uint64_t>(1e6 / c.l->o.call_rate);
	std::uint64_t now = 0;
	sd_event_now(sd_event_source_get_event(src), CLOCK_MONOTONIC, &now);
	// A fixed grid; after a stall of the loop it restarts from now, no burst.
	c.next_us += period;
	if (c.next_us < now)
		c.next_us = now + period;
	sd_event_source_set_time(src, c.next_us);
	sd_event_source_set_enabled(src, SD_EVENT_ONESHOT);
	if (c.in_flight) {
		++c.skipped;
		return 0;
	}
	sd_bus_slot *slot = nullptr;
	const int r = sd_bus_call_method_async(c.bus.get(), &slot, service, object, main_interface,
					       "GetSnapshot", on_reply, &c, "");
	if (r < 0) {
		++c.errors;
		if (c.first_error.empty())
			c.first_error = std::string("send: ") + std::strerror(-r);
		return 0;
	}
	c.call.reset(slot);
	c.in_flight = true;
	c.sent_at = c.l->now();
	++c.sent;
	return 0;
}

// The slow client: connects, matches every signal, sends calls whose replies it
// never reads, and is never processed again (not attached to the loop).
void join_slow(load &l)
{
	l.slow = connect(l.o.address, "slow-client");
	int r = sd_bus_add_match(l.slow.get(), nullptr, "type='signal'", nullptr, nullptr);
	if (r < 0)
		die("slow client AddMatch", r);
	for (unsigned i = 0; i < l.o.slow_calls; ++i) {
		sd_bus_message *m = nullptr;
		r = sd_bus_message_new_method_call(l.slow.get(), &m, service, object, main_interface,
						   "GetSnapshot");
		if (r < 0)
			die("slow client call", r);
		r = sd_bus_send(l.slow.get(), m, nullptr);
		sd_bus_message_unref(m);
		if (r < 0)
			die("slow client send", r);
		++l.slow_sent;
	}
	sd_bus_flush(l.slow.get());
	l.slow_joined = l.now();
}

struct mark_timer {
	load *l;
	std::string name;
	bool end;
	bool slow;
};

int on_mark(sd_event_source *, uint64_t, void *u) noexcept
{
	auto &m = *static_cast<mark_timer *>(u);
	if (m.slow) {
		join_slow(*m.l);
		return 0;
	}
	if (m.l->o.tiltd_pid > 0)
		m.l->samples.push_back(sample_proc(m.l->o.tiltd_pid, m.name, m.l->t0));
	if (m.end)
		sd_event_exit(m.l->event.get(), 0);
	return 0;
}

void add_mark(load &l, std::vector<std::unique_ptr<mark_timer>> &keep, double at, std::string name,
	      bool end, bool slow)
{
	keep.push_back(std::make_unique<mark_timer>(mark_timer{&l, std::move(name), end, slow}));
	sd_event_source *src = nullptr;
	const int r = sd_event_add_time(l.event.get(), &src, CLOCK_MONOTONIC, usec(l.t0 + at), 1, on_mark,
					keep.back().get());
	if (r < 0)
		die("sd_event_add_time", r);
	l.timers.emplace_back(src);
}

// Runs the loop until `done` or `limit` seconds passed.
template <class F>
bool run_until(load &l, double limit, F done)
{
	const double end = mono_s() + limit;
	while (!done()) {
		if (mono_s() > end)
			return false;
		const int r = sd_event_run(l.event.get(), 100000);
		if (r < 0)
			die("sd_event_run", r);
	}
	return true;
}

// Whether dbus-daemon dropped the slow client, the bytes waiting in its socket
// and the messages it finally reads.
std::string slow_verdict(load &l, std::uint64_t &waiting, int &socket_bytes)
{
	waiting = 0;
	socket_bytes = -1;
	if (!l.slow)
		return "absent";
	const int fd = sd_bus_get_fd(l.slow.get());
	if (fd < 0 || ioctl(fd, FIONREAD, &socket_bytes) < 0)
		socket_bytes = -1;
	for (std::uint64_t i = 0; i < 10000000; ++i) {
		sd_bus_message *m = nullptr;
		const int r = sd_bus_process(l.slow.get(), &m);
		if (m) {
			++waiting;
			sd_bus_message_unref(m);
		}
		if (r < 0)
			return "disconnected";
		if (r == 0)
			return "connected";
	}
	return "connected";
}

bool parse(int argc, char **argv, options &o)
{
	for (int i = 1; i < argc; ++i) {
		const std::string_view a(argv[i]);
		const auto eq = a.find('=');
		if (a.substr(0, 2) != "--" || eq == std::string_view::npos)
			return false;
		const std::string_view k = a.substr(2, eq - 2);
		const std::string v(a.substr(eq + 1));
		char *end = nullptr;
		const double num = std::strtod(v.c_str(), &end);
		const bool numeric = end != v.c_str() && *end == '\0' && std::isfinite(num);
		if (k == "address")
			o.address = v;
		else if (!numeric)
			return false;
		else if (k == "tiltd-pid")
			o.tiltd_pid = static_cast<int>(num);
		else if (k == "subscribers")
			o.subscribers = static_cast<unsigned>(num);
		else if (k == "callers")
			o.callers = static_cast<unsigned>(num);
		else if (k == "call-rate" && num > 0.0)
			o.call_rate = num;
		else if (k == "duration" && num > 0.0)
			o.duration = num;
		else if (k == "slow-at")
			o.slow_at = num;
		else if (k == "slow-calls")
			o.slow_calls = static_cast<unsigned>(num);
		else
			return false;
	}
	return !o.address.empty();
}

void print_json(load &l, double load_end)
{
	std::uint64_t waiting = 0;
	int socket_bytes = -1;
	const std::string verdict = slow_verdict(l, waiting, socket_bytes);
	std::printf("{\n  \"t0_monotonic\": %.6f,\n  \"duration\": %.3f,\n  \"load_end\": %.3f,\n", l.t0,
		    l.o.duration, load_end);
	std::printf("  \"slow\": {\"joined\": %.3f, \"calls_sent\": %llu, \"state\": \"%s\", "
		    "\"socket_bytes\": %d, \"messages_read\": %llu},\n",
		    l.slow_joined, static_cast<unsigned long long>(l.slow_sent), verdict.c_str(), socket_bytes,
		    static_cast<unsigned long long>(waiting));
	std::printf("  \"proc\": [");
	for (std::size_t i = 0; i < l.samples.size(); ++i) {
		const auto &s = l.samples[i];
		std::printf("%s\n    {\"mark\": \"%s\", \"t\": %.3f, \"cpu_ns\": %llu, \"vmrss_kb\": %ld, \"vmhwm_kb\": %ld, \"rssanon_kb\": %ld}",
			    i ? "," : "", s.mark.c_str(), s.t, static_cast<unsigned long long>(s.cpu_ns), s.rss_kb,
			    s.hwm_kb, s.anon_kb);
	}
	std::printf("\n  ],\n  \"subscribers\": [");
	for (std::size_t i = 0; i < l.subs.size(); ++i) {
		const auto &s = *l.subs[i];
		std::printf("%s\n    {\"id\": %u, \"window\": %.3f, \"main\": %llu, \"other\": %llu, \"after_slow\": %llu, "
			    "\"ts_span\": %.6f, \"max_dropped\": %llu, \"max_gap\": %.3f, \"error\": %d}",
			    i ? "," : "", s.id, load_end - s.match_sent,
			    static_cast<unsigned long long>(s.main_signals),
			    static_cast<unsigned long long>(s.other_signals),
			    static_cast<unsigned long long>(s.after_slow),
			    s.last_ts > s.first_ts ? static_cast<double>(s.last_ts - s.first_ts) * 1e-6 : 0.0,
			    static_cast<unsigned long long>(s.max_dropped), s.max_gap, s.error);
	}
	std::printf("\n  ],\n  \"callers\": [");
	for (std::size_t i = 0; i < l.callers.size(); ++i) {
		const auto &c = *l.callers[i];
		const auto plain = [](const std::string &in) {
			std::string out;
			for (const char ch : in)
				if (ch != '"' && ch != '\\' && static_cast<unsigned char>(ch) >= 0x20)
					out += ch;
			return out;
		};
		const std::string err = plain(c.first_error), bad = plain(c.first_bad);
		std::printf("%s\n    {\"id\": %u, \"sent\": %llu, \"answered\": %llu, \"errors\": %llu, \"skipped\": %llu, "
			    "\"after_slow\": %llu, \"max_dropped\": %llu, \"not_running\": %llu, \"no_pitch\": %llu, "
			    "\"max_latency\": %.4f, \"first_error\": \"%s\", \"first_bad\": \"%s\"}",
			    i ? "," : "", c.id, static_cast<unsigned long long>(c.sent),
			    static_cast<unsigned long long>(c.answered), static_cast<unsigned long long>(c.errors),
			    static_cast<unsigned long long>(c.skipped), static_cast<unsigned long long>(c.after_slow),
			    static_cast<unsigned long long>(c.max_dropped),
			    static_cast<unsigned long long>(c.not_running),
			    static_cast<unsigned long long>(c.no_pitch), c.max_latency, err.c_str(), bad.c_str());
	}
	std::printf("\n  ]\n}\n");
}

} // namespace

int main(int argc, char **argv)
{
	load l;
	if (!parse(argc, argv, l.o)) {
		std::fprintf(stderr,
			     "usage: load_client --address=BUS [--tiltd-pid=PID] [--subscribers=50] [--callers=10]\n"
			     "       [--call-rate=100] [--duration=30] [--slow-at=5 (<0: none)] [--slow-calls=256]\n");
		return 2;
	}
	sd_event *e = nullptr;
	int r = sd_event_new(&e);
	if (r < 0)
		die("sd_event_new", r);
	l.event.reset(e);
	l.t0 = mono_s();

	for (unsigned i = 0; i < l.o.subscribers; ++i) {
		auto s = std::make_unique<subscriber>();
		s->l = &l;
		s->id = i;
		s->bus = connect(l.o.address, "subscriber");
		if ((r = sd_bus_attach_event(s->bus.get(), e, 0)) < 0)
			die("sd_bus_attach_event", r);
		sd_bus_slot *slot = nullptr;
		s->match_sent = l.now();
		r = sd_bus_match_signal_async(s->bus.get(), &slot, nullptr, object, "org.freedesktop.DBus.Properties",
					      "PropertiesChanged", on_signal, on_installed, s.get());
		if (r < 0)
			die("sd_bus_match_signal_async", r);
		s->match.reset(slot);
		l.subs.push_back(std::move(s));
	}
	for (unsigned i = 0; i < l.o.callers; ++i) {
		auto c = std::make_unique<caller>();
		c->l = &l;
		c->id = i;
		c->bus = connect(l.o.address, "caller");
		if ((r = sd_bus_attach_event(c->bus.get(), e, 0)) < 0)
			die("sd_bus_attach_event", r);
		l.callers.push_back(std::move(c));
	}
	// Every match in place (a refused one counts as done: it is reported).
	if (!run_until(l, 30.0, [&] {
		    for (const auto &s : l.subs)
			    if (!s->installed && s->error == 0)
				    return false;
		    return true;
	    }))
		die("matches not installed within 30 s", ETIMEDOUT);

	// The load starts: times from here on are relative to the new t0; the
	// subscribers' windows keep their match time (negative now).
	const double shift = mono_s() - l.t0;
	for (auto &s : l.subs)
		s->match_sent -= shift;
	l.t0 += shift;
	l.running = true;
	std::fprintf(stderr, "load_client: %u subscribers and %u callers connected; load for %.0f s\n",
		     l.o.subscribers, l.o.callers, l.o.duration);
	if (l.o.tiltd_pid > 0)
		l.samples.push_back(sample_proc(l.o.tiltd_pid, "start", l.t0));
	for (auto &c : l.callers) {
		sd_event_source *src = nullptr;
		// Spread the callers over one period.
		c->next_us = usec(l.t0) + static_cast<std::uint64_t>(1e6 / l.o.call_rate * c->id / l.o.callers);
		r = sd_event_add_time(e, &src, CLOCK_MONOTONIC, c->next_us, 1, on_tick, c.get());
		if (r < 0)
			die("sd_event_add_time", r);
		c->timer.reset(src);
	}
	// A third of the way (the leak check's baseline, after start-up has
	// settled) and the middle.
	std::vector<std::unique_ptr<mark_timer>> marks;
	add_mark(l, marks, l.o.duration / 3.0, "third", false, false);
	add_mark(l, marks, l.o.duration / 2.0, "middle", false, false);
	if (l.o.slow_at >= 0.0 && l.o.slow_at < l.o.duration)
		add_mark(l, marks, l.o.slow_at, "slow", false, true);
	add_mark(l, marks, l.o.duration, "end", true, false);

	r = sd_event_loop(e);
	if (r < 0)
		die("sd_event_loop", r);
	const double load_end = l.now();
	for (auto &c : l.callers)
		c->timer.reset();
	print_json(l, load_end);
	return 0;
}
