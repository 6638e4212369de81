// SPDX-License-Identifier: MIT
// tiltctl's connection to tiltd: an owned sd-bus connection, calls that throw a
// bus_error naming the D-Bus error, and replies decoded into JSON values.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>
#include <systemd/sd-bus.h>

#include "commands.hpp"
#include "tilt1_api.hpp"

namespace tiltctl {

// tiltd's names, as tilt1_api.hpp defines them for both sides.
inline constexpr const char *tiltd_service = tilt1::bus_name;
inline constexpr const char *tiltd_path = tilt1::object_path;
inline constexpr const char *tiltd_interface = tilt1::main_interface;
inline constexpr const char *calibration_interface = tilt1::calibration_interface;

// Which bus to talk on; every online command takes --bus and --bus-address.
struct bus_options {
	std::string bus = "system"; // system | session
	std::string address;        // overrides --bus: a D-Bus address (unix:path=...)
	// --bus-timeout: the longest wait for the connection (authentication and
	// Hello) and for the answer to a call that does not set its own. A socket
	// that accepts and never answers, or a tiltd that hangs, ends in this.
	double timeout_s = default_bus_timeout_s;
	static constexpr double default_bus_timeout_s = 10.0;
};

void add_bus_options(CLI::App &cmd, bus_options &opts);

// A failed call or connection. `name` is the D-Bus error name (for a connection
// that failed, a synthetic one from errno) and decides the exit code.
class bus_error : public std::runtime_error {
public:
	bus_error(std::string name, const std::string &message);
	[[nodiscard]] const std::string &name() const { return name_; }
	[[nodiscard]] exit_code code() const;

private:
	std::string name_;
};

struct message_unref {
	void operator()(sd_bus_message *m) const { sd_bus_message_unref(m); }
};
using message_ptr = std::unique_ptr<sd_bus_message, message_unref>;

struct slot_unref {
	void operator()(sd_bus_slot *s) const { sd_bus_slot_unref(s); }
};
using slot_ptr = std::unique_ptr<sd_bus_slot, slot_unref>;

// Appends a call's arguments to the message; empty for no arguments.
using append_fn = std::function<void(sd_bus_message *)>;

// Throws bus_error for a negative sd-bus return code; `what` says what failed.
void check(int r, const char *what);

class bus_client {
public:
	explicit bus_client(const bus_options &opts);
	~bus_client();
	bus_client(const bus_client &) = delete;
	bus_client &operator=(const bus_client &) = delete;

	[[nodiscard]] sd_bus *get() const { return bus_; }

	// A method call on tiltd's object; returns the reply, throws bus_error.
	// `timeout` 0 is the --bus-timeout.
	message_ptr call(const char *interface, const char *member, const append_fn &append = {},
			 std::chrono::microseconds timeout = std::chrono::microseconds{0});

	// One property, decoded; throws bus_error (e.g. UnknownProperty).
	nlohmann::json property(const char *interface, const char *name);
	// Every property of an interface as a JSON object.
	nlohmann::json all_properties(const char *interface);

	// Process messages until `done()` or the deadline; returns false on timeout
	// or when interrupted (SIGINT/SIGTERM, see interrupted()).
	bool run_until(const std::function<bool()> &done, std::chrono::steady_clock::time_point deadline);

	// The --bus-timeout in effect.
	[[nodiscard]] std::chrono::microseconds timeout() const { return timeout_; }

private:
	// Until the bus is ready (authenticated, Hello answered) or the timeout.
	void wait_ready(const std::string &where);

	sd_bus *bus_ = nullptr;
	std::chrono::microseconds timeout_;
};

// The --bus-timeout in microseconds (at least 1 ms).
[[nodiscard]] std::chrono::microseconds bus_timeout(const bus_options &opts);

// Decode the value at the read position (any signature) into JSON: a{sv} and
// other dicts become objects, arrays and structs arrays, NaN stays NaN (dumped
// as null).
nlohmann::json read_value(sd_bus_message *m);

// Set by SIGINT/SIGTERM once install_interrupt_handler() ran: long waits stop.
void install_interrupt_handler();
bool interrupted();

// The answer to an asynchronous call: pass on_pending_reply and the object to
// sd_bus_call_async, run the bus until done, then throw_if_error().
struct pending_reply {
	bool done = false;
	message_ptr reply;
	std::string error_name;
	std::string error_message;

	// A method error as bus_error; nothing once the reply came.
	void throw_if_error() const;
};
extern "C" int on_pending_reply(sd_bus_message *m, void *userdata, sd_bus_error *);

} // namespace tiltctl
