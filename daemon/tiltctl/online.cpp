// SPDX-License-Identifier: MIT
// Online subcommands, the client of tiltd over D-Bus: status, get, watch here;
// calibration, export and import in calibration_commands.cpp.
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <memory>
#include <string_view>
#include <vector>

#include "bus_client.hpp"
#include "commands.hpp"
#include "online_support.hpp"
#include "prompt.hpp"
#include "tilt/error.hpp"

namespace tiltctl {
namespace {

// Every property of both interfaces, in the documented order.
using tilt1::properties;
using property_name = tilt1::property_info;

const property_name &find_property(const std::string &name)
{
	auto lower = [](std::string_view s) {
		std::string r(s);
		for (auto &c : r)
			c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
		return r;
	};
	for (const auto &p : properties)
		if (lower(p.name) == lower(name))
			return p;
	std::string known;
	for (const auto &p : properties)
		known += std::string(known.empty() ? "" : ", ") + p.name;
	throw usage_error("unknown property '" + name + "'; known: " + known);
}

double number(const nlohmann::json &v)
{
	return v.is_number() ? v.get<double>() : std::nan("");
}

// µs since the epoch (CLOCK_REALTIME) as ISO 8601 UTC with milliseconds.
std::string format_time(std::uint64_t usec)
{
	if (usec == 0)
		return "never";
	const auto secs = static_cast<std::time_t>(usec / 1000000);
	std::tm tm{};
	gmtime_r(&secs, &tm);
	std::array<char, 64> buf{};
	const auto n = std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%S", &tm);
	std::snprintf(buf.data() + n, buf.size() - n, ".%03uZ",
		      static_cast<unsigned>(usec / 1000 % 1000));
	return buf.data();
}

std::string angle(const nlohmann::json &v)
{
	const double d = number(v);
	if (std::isnan(d))
		return "n/a";
	std::array<char, 32> buf{};
	std::snprintf(buf.data(), buf.size(), "%+.2f°", d);
	return buf.data();
}

// --- status -------------------------------------------------------------------

void print_status(const nlohmann::json &s)
{
	auto str = [&](const char *k) { return s.contains(k) ? format_value(s[k]) : "n/a"; };
	const double acc = s.contains("Accuracy") ? number(s["Accuracy"]) : std::nan("");
	std::array<char, 32> accuracy{};
	if (std::isnan(acc))
		std::snprintf(accuracy.data(), accuracy.size(), "(accuracy n/a)");
	else
		std::snprintf(accuracy.data(), accuracy.size(), "± %.2f°", acc);

	std::printf("Sensor:       %s\n", str("Sensor").c_str());
	std::printf("State:        %s\n", str("SensorState").c_str());
	std::printf("Pitch:        %s %s\n", angle(s.value("Pitch", nlohmann::json())).c_str(),
		    accuracy.data());
	std::printf("Roll:         %s %s\n", angle(s.value("Roll", nlohmann::json())).c_str(),
		    accuracy.data());
	const double t = s.contains("Temperature") ? number(s["Temperature"]) : std::nan("");
	if (std::isnan(t))
		std::printf("Temperature:  n/a\n");
	else
		std::printf("Temperature:  %.1f °C\n", t);
	std::printf("Yaw rate:     %s °/s\n", str("YawRate").c_str());
	std::printf("Stationary:   %s\n", str("Stationary").c_str());
	std::printf("Calibration:  %s\n", str("CalibrationState").c_str());
	std::printf("Rate:         %s Hz, mean of %s samples\n", str("SampleRate").c_str(),
		    str("Averaging").c_str());
	const auto ts = s.contains("Timestamp") && s["Timestamp"].is_number_unsigned()
				? s["Timestamp"].get<std::uint64_t>()
				: 0;
	std::printf("Updated:      %s\n", format_time(ts).c_str());
}

// The in-service offset tracking (Calibration.Offset*): state, periods, and per
// axis the correction with its 3σ uncertainty, mg.
void print_tracking(const nlohmann::json &c)
{
	const std::string state = c.value("OffsetTracking", std::string("n/a"));
	std::printf("Offset track: %s", state.c_str());
	if (c.contains("OffsetPeriods") && c.contains("OffsetPeriodsSeen"))
		std::printf(", %s of %s stationary periods used", format_value(c["OffsetPeriods"]).c_str(),
			    format_value(c["OffsetPeriodsSeen"]).c_str());
	std::printf("\n");
	const auto &corr = c.value("OffsetCorrection", nlohmann::json::array());
	const auto &unc = c.value("OffsetUncertainty", nlohmann::json::array());
	if (state != "tracking" || !corr.is_array() || !unc.is_array() || corr.size() != unc.size())
		return;
	std::printf("Offset corr:  ");
	for (std::size_t i = 0; i < corr.size(); ++i)
		std::printf("%s%c %+.2f ± %.2f mg", i ? ", " : "", "xyz"[i % 3], number(corr[i]),
			    number(unc[i]));
	std::printf("\n");
}

void cmd_status(context &ctx, const bus_options &opts)
{
	bus_client bus(opts);
	auto reply = bus.call(tiltd_interface, "GetSnapshot");
	auto snapshot = read_value(reply.get());
	nlohmann::json tracking = nlohmann::json::object();
	for (const char *k : {"OffsetTracking", "OffsetPeriods", "OffsetPeriodsSeen", "OffsetCorrection",
			      "OffsetUncertainty"})
		tracking[k] = bus.property(calibration_interface, k);
	if (ctx.json) {
		snapshot.update(tracking);
		print_json(snapshot);
	} else {
		print_status(snapshot);
		print_tracking(tracking);
	}
	// A script asking "is there an inclination?" gets its answer from the code.
	const auto state = snapshot.value("SensorState", std::string());
	if (state == tilt1::sensor_state::no_sensor)
		ctx.result = exit_unavailable;
	else if (state != tilt1::sensor_state::running)
		ctx.result = exit_failure;
}

// --- get ----------------------------------------------------------------------

void cmd_get(context &ctx, const bus_options &opts, const std::vector<std::string> &names)
{
	std::vector<const property_name *> wanted;
	for (const auto &n : names)
		wanted.push_back(&find_property(n));

	bus_client bus(opts);
	nlohmann::json values = nlohmann::json::object();
	if (wanted.empty()) {
		for (const char *iface : {tiltd_interface, calibration_interface}) {
			const auto all = bus.all_properties(iface);
			for (const auto &[k, v] : all.items())
				values[k] = v;
		}
		for (const auto &p : properties)
			if (values.contains(p.name))
				wanted.push_back(&p);
	} else {
		for (const auto *p : wanted)
			values[p->name] = bus.property(p->interface, p->name);
	}

	if (ctx.json) {
		nlohmann::json out = nlohmann::json::object();
		for (const auto *p : wanted)
			out[p->name] = values[p->name];
		print_json(out);
	} else if (names.size() == 1) {
		// One property: the bare value, for $(tiltctl get Pitch).
		std::printf("%s\n", format_value(values[wanted[0]->name], 9).c_str());
	} else {
		for (const auto *p : wanted)
			std::printf("%s=%s\n", p->name, format_value(values[p->name], 9).c_str());
	}
}

// --- watch --------------------------------------------------------------------

struct watch_state {
	context *ctx = nullptr;
	unsigned seen = 0;
	std::exception_ptr error;
};

std::uint64_t now_realtime_us()
{
	using namespace std::chrono;
	return static_cast<std::uint64_t>(
		duration_cast<microseconds>(system_clock::now().time_since_epoch()).count());
}

void print_change(const context &ctx, sd_bus_message *m)
{
	const auto interface = read_value(m);
	const auto changed = read_value(m);
	const auto invalidated = read_value(m);
	const auto t = now_realtime_us();
	if (ctx.json) {
		print_json({{"time", t},
			    {"interface", interface},
			    {"changed", changed},
			    {"invalidated", invalidated}});
		return;
	}
	std::string line = format_time(t);
	const std::string prefix = interface == calibration_interface ? "Calibration." : "";
	for (const auto &p : properties) // the documented order, not the wire order
		if (changed.contains(p.name))
			line += " " + prefix + p.name + "=" + format_value(changed[p.name]);
	for (const auto &[k, v] : changed.items())
		if (std::none_of(properties.begin(), properties.end(),
				 [&](const auto &p) { return k == p.name; }))
			line += " " + prefix + k + "=" + format_value(v);
	for (const auto &n : invalidated)
		line += " " + prefix + n.get<std::string>() + "=?";
	std::printf("%s\n", line.c_str());
}

extern "C" int on_properties_changed(sd_bus_message *m, void *userdata, sd_bus_error *)
{
	auto *st = static_cast<watch_state *>(userdata);
	try {
		print_change(*st->ctx, m);
		std::fflush(stdout);
		++st->seen;
	} catch (...) {
		st->error = std::current_exception();
	}
	return 0;
}

void cmd_watch(context &ctx, const bus_options &opts, unsigned count, double timeout_s)
{
	// --timeout bounds the whole watch, the connection and the first Ping too.
	bus_options bounded = opts;
	if (timeout_s > 0)
		bounded.timeout_s = std::min(bounded.timeout_s, timeout_s);
	bus_client bus(bounded);
	watch_state st;
	st.ctx = &ctx;
	sd_bus_slot *raw = nullptr;
	check(sd_bus_match_signal(bus.get(), &raw, tiltd_service, tiltd_path,
				  "org.freedesktop.DBus.Properties", "PropertiesChanged",
				  on_properties_changed, &st),
	      "Failed to subscribe to PropertiesChanged");
	slot_ptr slot{raw};
	// Fail early and clearly when tiltd is not there rather than waiting forever.
	bus.call("org.freedesktop.DBus.Peer", "Ping");

	using namespace std::chrono;
	const auto deadline = timeout_s > 0
				      ? steady_clock::now() + duration_cast<steady_clock::duration>(
								      duration<double>(timeout_s))
				      : steady_clock::time_point::max();
	install_interrupt_handler();
	bus.run_until([&] { return st.error || (count > 0 && st.seen >= count); }, deadline);
	if (st.error)
		std::rethrow_exception(st.error);
	if (count > 0 && st.seen < count && !interrupted()) {
		std::fprintf(stderr, "tiltctl: watch: %u of %u changes within %g s\n", st.seen,
			     count, timeout_s);
		ctx.result = exit_failure;
	}
}

} // namespace

void run_online(context &ctx, const std::function<void()> &body)
{
	try {
		body();
	} catch (const bus_error &e) {
		std::fprintf(stderr, "tiltctl: %s\n", e.what());
		if (e.code() == exit_unavailable && e.name() != tilt1::error::no_sensor)
			std::fprintf(stderr, "tiltctl: is tiltd running? (systemctl status tiltd)\n");
		if (e.code() == exit_denied)
			std::fprintf(stderr, "tiltctl: calibration needs root or membership in "
					     "group tilt\n");
		ctx.result = e.code();
	} catch (const prompt_cancelled &e) {
		std::fprintf(stderr, "tiltctl: cancelled: %s\n", e.what());
		ctx.result = exit_failure;
	}
}

std::string format_value(const nlohmann::json &v, int digits)
{
	if (v.is_boolean())
		return v.get<bool>() ? "yes" : "no";
	if (v.is_string())
		return v.get<std::string>();
	if (v.is_number_float()) {
		const double d = v.get<double>();
		if (std::isnan(d))
			return "n/a";
		std::array<char, 40> buf{};
		std::snprintf(buf.data(), buf.size(), "%.*g", digits, d);
		return buf.data();
	}
	if (v.is_null())
		return "n/a";
	return v.dump();
}

void print_json(const nlohmann::json &v)
{
	std::printf("%s\n", v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
}

void add_online_commands(CLI::App &app, context &ctx)
{
	{
		auto *cmd = app.add_subcommand("status", "Show tiltd's reading: sensor, state, "
							 "pitch/roll ± accuracy, temperature, calibration, rate");
		auto opts = std::make_shared<bus_options>();
		add_bus_options(*cmd, *opts);
		cmd->callback([&ctx, opts] { run_online(ctx, [&] { cmd_status(ctx, *opts); }); });
	}
	{
		auto *cmd = app.add_subcommand("get", "Print properties of tiltd (all without names)");
		auto opts = std::make_shared<bus_options>();
		auto names = std::make_shared<std::vector<std::string>>();
		add_bus_options(*cmd, *opts);
		cmd->add_option("PROPERTY", *names, "Pitch, Roll, Accuracy, ..., Captures, Pending");
		cmd->callback([&ctx, opts, names] {
			run_online(ctx, [&] { cmd_get(ctx, *opts, *names); });
		});
	}
	{
		auto *cmd = app.add_subcommand("watch", "Print a line for every property change "
							"(PropertiesChanged) until interrupted");
		auto opts = std::make_shared<bus_options>();
		auto count = std::make_shared<unsigned>(0);
		auto timeout = std::make_shared<double>(0.0);
		add_bus_options(*cmd, *opts);
		cmd->add_option("--count,-n", *count, "Stop after N changes (0: no limit)");
		cmd->add_option("--timeout,-t", *timeout,
				"Stop after S seconds; with --count, too few changes fail")
			->check(CLI::NonNegativeNumber);
		cmd->callback([&ctx, opts, count, timeout] {
			run_online(ctx, [&] { cmd_watch(ctx, *opts, *count, *timeout); });
		});
	}
	add_measure_command(app, ctx);
	add_calibration_commands(app, ctx);
}

} // namespace tiltctl
