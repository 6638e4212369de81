// SPDX-License-Identifier: MIT
#include "bus_client.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <cstring>
#include <string_view>

namespace tiltctl {
namespace {

// sd_bus_error is a C struct with owned strings; free it whatever happens.
struct owned_error {
	sd_bus_error e = SD_BUS_ERROR_NULL;
	owned_error() = default;
	~owned_error() { sd_bus_error_free(&e); }
	owned_error(const owned_error &) = delete;
	owned_error &operator=(const owned_error &) = delete;
};

volatile std::sig_atomic_t got_signal = 0;

extern "C" void on_signal(int)
{
	got_signal = 1;
}

} // namespace

void add_bus_options(CLI::App &cmd, bus_options &opts)
{
	cmd.add_option("--bus", opts.bus, "The bus tiltd is on")
		->check(CLI::IsMember({"system", "session"}))
		->capture_default_str();
	cmd.add_option("--bus-address", opts.address,
		       "Connect to this D-Bus address instead (e.g. unix:path=/run/x/bus)");
	cmd.add_option("--bus-timeout", opts.timeout_s,
		       "Seconds to wait for the bus to answer the connection and each call")
		->check(CLI::Range(0.001, 3600.0))
		->capture_default_str();
}

std::chrono::microseconds bus_timeout(const bus_options &opts)
{
	const double s = std::isfinite(opts.timeout_s) ? std::clamp(opts.timeout_s, 0.001, 3600.0)
						       : bus_options::default_bus_timeout_s;
	return std::chrono::microseconds{static_cast<long long>(s * 1e6)};
}

bus_error::bus_error(std::string name, const std::string &message)
	: std::runtime_error(name + ": " + message), name_(std::move(name))
{
}

exit_code bus_error::code() const
{
	static constexpr std::array unavailable{
		"org.freedesktop.DBus.Error.ServiceUnknown",
		"org.freedesktop.DBus.Error.NameHasNoOwner",
		"org.freedesktop.DBus.Error.NoServer",
		"org.freedesktop.DBus.Error.Disconnected",
		// Nothing answered within --bus-timeout: a hung tiltd or bus.
		"org.freedesktop.DBus.Error.Timeout",
		"org.freedesktop.DBus.Error.NoReply",
		// A connection that broke after it was made (sd-bus names errnos so).
		"System.Error.ECONNREFUSED",
		"System.Error.ECONNRESET",
		"System.Error.ENOTCONN",
		"System.Error.EHOSTUNREACH",
		"System.Error.ENETUNREACH",
		"System.Error.EPIPE",
		"org.freedesktop.systemd1.NoSuchUnit",
		tilt1::error::no_sensor,
	};
	static constexpr std::array denied{
		"org.freedesktop.DBus.Error.AccessDenied",
		"org.freedesktop.DBus.Error.InteractiveAuthorizationRequired",
		tilt1::error::access_denied,
	};
	static constexpr std::array usage{
		tilt1::error::invalid_argument,
		"org.freedesktop.DBus.Error.InvalidArgs",
	};
	auto in = [this](const auto &names) {
		return std::find(names.begin(), names.end(), std::string_view{name_}) != names.end();
	};
	if (in(unavailable))
		return exit_unavailable;
	if (in(denied))
		return exit_denied;
	if (in(usage))
		return exit_usage;
	return exit_failure;
}

void check(int r, const char *what)
{
	if (r >= 0)
		return;
	owned_error err;
	sd_bus_error_set_errno(&err.e, r);
	throw bus_error(err.e.name ? err.e.name : "org.freedesktop.DBus.Error.Failed",
			std::string(what) + ": " + std::strerror(-r));
}

bus_client::bus_client(const bus_options &opts) : timeout_(bus_timeout(opts))
{
	int r = 0;
	std::string where;
	if (!opts.address.empty()) {
		where = opts.address;
		r = sd_bus_new(&bus_);
		if (r >= 0)
			r = sd_bus_set_address(bus_, opts.address.c_str());
		if (r >= 0)
			r = sd_bus_set_bus_client(bus_, 1);
		if (r >= 0)
			r = sd_bus_start(bus_);
	} else if (opts.bus == "session") {
		where = "the session bus";
		r = sd_bus_open_user(&bus_);
	} else {
		where = "the system bus";
		r = sd_bus_open_system(&bus_);
	}
	if (r >= 0)
		r = sd_bus_set_method_call_timeout(bus_, static_cast<std::uint64_t>(timeout_.count()));
	if (r < 0) {
		// Not flushed: a flush waits for a connection that may never come.
		bus_ = sd_bus_close_unref(bus_);
		// No bus means no tiltd either: the caller reports "unavailable".
		throw bus_error("org.freedesktop.DBus.Error.NoServer",
				"cannot connect to " + where + ": " + std::strerror(-r));
	}
	try {
		wait_ready(where);
	} catch (...) {
		bus_ = sd_bus_close_unref(bus_);
		throw;
	}
}

bus_client::~bus_client()
{
	// A flush on a bus that is not running would wait for it to come up.
	if (sd_bus_is_ready(bus_) > 0)
		sd_bus_flush(bus_);
	sd_bus_close_unref(bus_);
}

void bus_client::wait_ready(const std::string &where)
{
	// sd-bus connects in the background (a TCP connect, authentication, Hello)
	// and would wait up to its own 90 s authentication timeout at the first
	// call; a refused or broken connection would surface there as a plain errno.
	// Wait here, bounded, and name the outcome.
	using namespace std::chrono;
	const auto deadline = steady_clock::now() + timeout_;
	auto unreachable = [&](int r) {
		return bus_error("org.freedesktop.DBus.Error.NoServer",
				 "cannot connect to " + where + ": " + std::strerror(-r));
	};
	for (;;) {
		int r = sd_bus_is_ready(bus_);
		if (r > 0)
			return;
		if (r < 0)
			throw unreachable(r);
		r = sd_bus_process(bus_, nullptr);
		if (r < 0)
			throw unreachable(r);
		if (r > 0)
			continue;
		const auto now = steady_clock::now();
		if (now >= deadline) {
			std::array<char, 32> secs{};
			std::snprintf(secs.data(), secs.size(), "%g",
				      duration<double>(timeout_).count());
			throw bus_error("org.freedesktop.DBus.Error.Timeout",
					"no answer from " + where + " within " + secs.data() +
						" s (--bus-timeout): nothing there speaks D-Bus, or it hangs");
		}
		const auto wait = std::min(duration_cast<microseconds>(deadline - now),
					   microseconds{200000});
		r = sd_bus_wait(bus_, static_cast<std::uint64_t>(wait.count()));
		if (r < 0 && r != -EINTR)
			throw unreachable(r);
	}
}

message_ptr bus_client::call(const char *interface, const char *member, const append_fn &append,
			     std::chrono::microseconds timeout)
{
	sd_bus_message *raw = nullptr;
	check(sd_bus_message_new_method_call(bus_, &raw, tiltd_service, tiltd_path, interface,
					     member),
	      "Failed to create a method call");
	message_ptr m{raw};
	if (append)
		append(m.get());

	owned_error err;
	sd_bus_message *reply = nullptr;
	const int r = sd_bus_call(bus_, m.get(), static_cast<std::uint64_t>(timeout.count()),
				  &err.e, &reply);
	if (r < 0) {
		if (r == -ETIMEDOUT) {
			const auto waited = timeout.count() > 0 ? timeout : timeout_;
			std::array<char, 32> secs{};
			std::snprintf(secs.data(), secs.size(), "%g",
				      std::chrono::duration<double>(waited).count());
			throw bus_error("org.freedesktop.DBus.Error.Timeout",
					std::string(member) + ": no answer from tiltd within " +
						secs.data() + " s");
		}
		if (sd_bus_error_is_set(&err.e))
			throw bus_error(err.e.name, err.e.message ? err.e.message : "");
		check(r, member);
	}
	return message_ptr{reply};
}

nlohmann::json bus_client::property(const char *interface, const char *name)
{
	auto reply = call("org.freedesktop.DBus.Properties", "Get", [&](sd_bus_message *m) {
		check(sd_bus_message_append(m, "ss", interface, name), "Failed to append");
	});
	return read_value(reply.get());
}

nlohmann::json bus_client::all_properties(const char *interface)
{
	auto reply = call("org.freedesktop.DBus.Properties", "GetAll", [&](sd_bus_message *m) {
		check(sd_bus_message_append(m, "s", interface), "Failed to append");
	});
	return read_value(reply.get());
}

bool bus_client::run_until(const std::function<bool()> &done,
			   std::chrono::steady_clock::time_point deadline)
{
	using namespace std::chrono;
	while (!done()) {
		if (interrupted())
			return false;
		const int r = sd_bus_process(bus_, nullptr);
		check(r, "Failed to process bus messages");
		if (r > 0)
			continue;
		const auto now = steady_clock::now();
		if (now >= deadline)
			return false;
		// Wake up now and then to notice a signal even if EINTR was missed.
		const auto wait = std::min(duration_cast<microseconds>(deadline - now),
					   microseconds{200000});
		const int w = sd_bus_wait(bus_, static_cast<std::uint64_t>(wait.count()));
		if (w < 0 && w != -EINTR)
			check(w, "Failed to wait for the bus");
	}
	return true;
}

nlohmann::json read_value(sd_bus_message *m)
{
	char type = 0;
	const char *contents = nullptr;
	check(sd_bus_message_peek_type(m, &type, &contents), "Failed to parse the reply");

	auto basic = [m, type](auto v) {
		check(sd_bus_message_read_basic(m, type, &v), "Failed to read a value");
		return v;
	};
	switch (type) {
	case SD_BUS_TYPE_DOUBLE:
		return basic(0.0);
	case SD_BUS_TYPE_BOOLEAN:
		return basic(0) != 0;
	case SD_BUS_TYPE_STRING:
	case SD_BUS_TYPE_OBJECT_PATH:
	case SD_BUS_TYPE_SIGNATURE:
		return std::string(basic(static_cast<const char *>(nullptr)));
	case SD_BUS_TYPE_BYTE:
		return basic(std::uint8_t{0});
	case SD_BUS_TYPE_INT16:
		return basic(std::int16_t{0});
	case SD_BUS_TYPE_UINT16:
		return basic(std::uint16_t{0});
	case SD_BUS_TYPE_INT32:
		return basic(std::int32_t{0});
	case SD_BUS_TYPE_UINT32:
		return basic(std::uint32_t{0});
	case SD_BUS_TYPE_INT64:
		return basic(std::int64_t{0});
	case SD_BUS_TYPE_UINT64:
		return basic(std::uint64_t{0});
	case SD_BUS_TYPE_VARIANT: {
		check(sd_bus_message_enter_container(m, type, contents), "Failed to read a variant");
		auto v = read_value(m);
		check(sd_bus_message_exit_container(m), "Failed to read a variant");
		return v;
	}
	case SD_BUS_TYPE_STRUCT: {
		check(sd_bus_message_enter_container(m, type, contents), "Failed to read a struct");
		auto v = nlohmann::json::array();
		while (sd_bus_message_at_end(m, 0) == 0)
			v.push_back(read_value(m));
		check(sd_bus_message_exit_container(m), "Failed to read a struct");
		return v;
	}
	case SD_BUS_TYPE_ARRAY: {
		check(sd_bus_message_enter_container(m, type, contents), "Failed to read an array");
		nlohmann::json v;
		if (contents[0] == SD_BUS_TYPE_DICT_ENTRY_BEGIN) {
			v = nlohmann::json::object();
			// "{sv}" -> "sv": the signature inside the dict entry.
			const std::string inner(contents + 1, std::strlen(contents) - 2);
			for (;;) {
				const int r = sd_bus_message_enter_container(
					m, SD_BUS_TYPE_DICT_ENTRY, inner.c_str());
				check(r, "Failed to read a dictionary");
				if (r == 0)
					break;
				auto key = read_value(m);
				auto value = read_value(m);
				v[key.is_string() ? key.get<std::string>() : key.dump()] =
					std::move(value);
				check(sd_bus_message_exit_container(m), "Failed to read a dictionary");
			}
		} else {
			v = nlohmann::json::array();
			while (sd_bus_message_at_end(m, 0) == 0)
				v.push_back(read_value(m));
		}
		check(sd_bus_message_exit_container(m), "Failed to read an array");
		return v;
	}
	default:
		throw bus_error("org.freedesktop.DBus.Error.InvalidSignature",
				std::string("cannot decode D-Bus type '") + type + "'");
	}
}

void install_interrupt_handler()
{
	struct sigaction sa {};
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, nullptr);
	sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted()
{
	return got_signal != 0;
}

void pending_reply::throw_if_error() const
{
	if (!error_name.empty())
		throw bus_error(error_name, error_message);
}

extern "C" int on_pending_reply(sd_bus_message *m, void *userdata, sd_bus_error *)
{
	auto *p = static_cast<pending_reply *>(userdata);
	p->done = true;
	if (sd_bus_message_is_method_error(m, nullptr)) {
		const sd_bus_error *e = sd_bus_message_get_error(m);
		p->error_name = e && e->name ? e->name : "org.freedesktop.DBus.Error.Failed";
		p->error_message = e && e->message ? e->message : "";
	} else {
		p->reply.reset(sd_bus_message_ref(m));
	}
	return 0;
}

} // namespace tiltctl
