// SPDX-License-Identifier: MIT
// tiltctl cal ...: guided calibration through tiltd (org.tiltd.Tilt1.Calibration),
// and tiltctl export/import of the stored calibration.
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "bus_client.hpp"
#include "commands.hpp"
#include "online_support.hpp"
#include "progress.hpp"
#include "prompt.hpp"
#include "tilt/atomic_file.hpp"
#include "tilt/error.hpp"
#include "tilt/read_file.hpp"
#include "tilt/store.hpp"

namespace tiltctl {
namespace {

constexpr unsigned default_samples = 1000;

struct cal_options {
	bus_options bus;
	unsigned samples = default_samples;
	bool yes = false;
	bool no_commit = false;
};

void add_common(CLI::App &cmd, cal_options &o, bool captures)
{
	add_bus_options(cmd, o.bus);
	if (captures)
		cmd.add_option("--samples,-s", o.samples,
			       "Stationary samples averaged per position (16..100000)")
			->capture_default_str();
	cmd.add_flag("--yes,-y", o.yes, "Do not wait for Enter or ask: for scripts");
}

std::string instruction(const std::string &position)
{
	if (position == "level")
		return "Place the part level (+Z points up)";
	if (position.rfind("angle:", 0) == 0)
		return "Tilt the part by " + position.substr(6) + "° about its Y axis";
	if (position.rfind("pitch:", 0) == 0)
		return "Tilt the part by " + position.substr(6) + "° about its Y axis";
	if (position.rfind("roll:", 0) == 0)
		return "Tilt the part by " + position.substr(5) + "° about its X axis";
	if (position.size() == 2 && (position[0] == '+' || position[0] == '-'))
		return "Turn the part so " + std::string(1, position[0]) +
		       static_cast<char>(std::toupper(static_cast<unsigned char>(position[1]))) +
		       " points up";
	return "Put the part in position " + position;
}

// --- one capture with its progress ------------------------------------------------

struct capture_state {
	progress *bar = nullptr;
	pending_reply call;
	std::exception_ptr error;
};

extern "C" int on_capture_progress(sd_bus_message *m, void *userdata, sd_bus_error *)
{
	auto *st = static_cast<capture_state *>(userdata);
	try {
		const char *position = nullptr;
		std::uint32_t done = 0;
		std::uint32_t total = 0;
		check(sd_bus_message_read(m, "suu", &position, &done, &total),
		      "Failed to read CaptureProgress");
		st->bar->update(position, done, total);
	} catch (...) {
		st->error = std::current_exception();
	}
	return 0;
}

std::chrono::microseconds capture_timeout(bus_client &bus, unsigned samples)
{
	double rate = 0.0;
	try {
		rate = bus.property(tiltd_interface, "SampleRate").get<double>();
	} catch (const std::exception &) {
		// Unknown rate: fall back to a slow part below.
	}
	if (!(rate > 0.0))
		rate = 10.0;
	// Room for restarts when the part moves (tiltd gives up after 10 s of motion).
	const double seconds = std::max(60.0, 4.0 * samples / rate + 30.0);
	return std::chrono::microseconds{static_cast<long long>(seconds * 1e6)};
}

nlohmann::json capture(bus_client &bus, const std::string &position, unsigned samples)
{
	progress bar;
	capture_state st;
	st.bar = &bar;

	sd_bus_slot *raw = nullptr;
	check(sd_bus_match_signal(bus.get(), &raw, tiltd_service, tiltd_path,
				  calibration_interface, "CaptureProgress", on_capture_progress, &st),
	      "Failed to subscribe to CaptureProgress");
	slot_ptr progress_slot{raw};

	const auto timeout = capture_timeout(bus, samples);
	sd_bus_message *m = nullptr;
	check(sd_bus_message_new_method_call(bus.get(), &m, tiltd_service, tiltd_path,
					     calibration_interface, "Capture"),
	      "Failed to create Capture");
	message_ptr call{m};
	check(sd_bus_message_append(call.get(), "su", position.c_str(), samples),
	      "Failed to append");
	raw = nullptr;
	check(sd_bus_call_async(bus.get(), &raw, call.get(), on_pending_reply, &st.call,
				static_cast<std::uint64_t>(timeout.count())),
	      "Failed to call Capture");
	slot_ptr reply_slot{raw};

	install_interrupt_handler();
	bus.run_until([&] { return st.call.done || st.error; }, std::chrono::steady_clock::time_point::max());
	bar.finish();
	if (st.error)
		std::rethrow_exception(st.error);
	if (!st.call.done) {
		// Interrupted: do not leave tiltd averaging for nobody.
		try {
			bus.call(calibration_interface, "CancelCapture");
		} catch (const bus_error &) {
			// The capture may have ended meanwhile; nothing left to cancel.
		}
		throw prompt_cancelled("interrupted; the capture at " + position + " was cancelled");
	}
	st.call.throw_if_error();
	return read_value(st.call.reply.get());
}

void print_capture(const nlohmann::json &r)
{
	auto num = [&](const char *k) {
		return r.contains(k) && r[k].is_number() ? r[k].get<double>() : std::nan("");
	};
	std::fprintf(stderr, "captured %s: %s samples at %.2f °C, a = (%+.5f, %+.5f, %+.5f) g, "
			     "noise %.3f mg rms\n",
		     r.value("Position", std::string("?")).c_str(),
		     format_value(r.value("Samples", nlohmann::json())).c_str(), num("Temperature"),
		     num("AccelX"), num("AccelY"), num("AccelZ"), num("NoiseRms"));
}

// The daemon returns calibrations as JSON text; show it indented when it parses.
void print_calibration(const std::string &text, bool json)
{
	const auto parsed = nlohmann::json::parse(text, nullptr, false);
	if (parsed.is_discarded())
		std::printf("%s\n", text.c_str());
	else if (json)
		print_json(parsed);
	else
		std::printf("%s\n", parsed.dump(2).c_str());
}

std::string call_string(bus_client &bus, const char *member, const append_fn &append = {})
{
	auto reply = bus.call(calibration_interface, member, append);
	const char *s = nullptr;
	check(sd_bus_message_read(reply.get(), "s", &s), member);
	return s;
}

void report_active(bus_client &bus)
{
	const auto state = bus.property(tiltd_interface, "CalibrationState");
	const auto accuracy = bus.property(tiltd_interface, "Accuracy");
	std::fprintf(stderr, "calibration now: %s, accuracy ± %s°\n", format_value(state).c_str(),
		     format_value(accuracy, 3).c_str());
}

extern "C" int on_accuracy_changed(sd_bus_message *m, void *userdata, sd_bus_error *)
{
	try {
		const auto interface = read_value(m);
		const auto changed = read_value(m);
		if (changed.contains("Accuracy"))
			*static_cast<bool *>(userdata) = true;
	} catch (...) {
		// Not the change we wait for; the wait ends by its timeout.
	}
	return 0;
}

// `method` (Commit, Reset) changes the calibration in use; the accuracy shown
// afterwards is the one of the next published reading, not the stale one.
void apply_and_report(bus_client &bus, const char *method, const append_fn &append = {})
{
	bool changed = false;
	sd_bus_slot *raw = nullptr;
	check(sd_bus_match_signal(bus.get(), &raw, tiltd_service, tiltd_path,
				  "org.freedesktop.DBus.Properties", "PropertiesChanged",
				  on_accuracy_changed, &changed),
	      "Failed to subscribe to PropertiesChanged");
	slot_ptr slot{raw};
	bus.call(calibration_interface, method, append);
	bus.run_until([&] { return changed; },
		      std::chrono::steady_clock::now() + std::chrono::seconds(2));
	report_active(bus);
}

// A line or two about a calibration in the store format, for the flows.
void print_summary(const std::string &text)
{
	const auto c = nlohmann::json::parse(text, nullptr, false);
	if (c.is_discarded() || !c.is_object()) {
		std::printf("%s\n", text.c_str());
		return;
	}
	std::string line = "computed: " + c.value("steps", std::string("?"));
	if (c.contains("residual_rms_mg") && c["residual_rms_mg"].is_number())
		line += ", residual " + format_value(c["residual_rms_mg"], 3) + " mg rms";
	if (c.contains("axes") && c["axes"].is_object())
		for (const auto &[name, a] : c["axes"].items()) {
			const auto off = a.value("offset_g", nlohmann::json::object()).value("c", 0.0);
			const auto gain = a.value("gain", nlohmann::json::object()).value("c", 1.0);
			std::array<char, 96> b{};
			std::snprintf(b.data(), b.size(), "; %s offset %+.2f mg gain %.5f", name.c_str(),
				      off * 1000.0, gain);
			line += b.data();
		}
	std::printf("%s\n", line.c_str());
}

// Commit the pending calibration, after asking; false when it stays pending.
bool maybe_commit(bus_client &bus, const cal_options &o)
{
	if (o.no_commit || !confirm("Apply and store this calibration?", o.yes)) {
		std::fprintf(stderr, "The calibration stays pending: 'tiltctl cal commit' applies "
				     "it, 'tiltctl cal reset' drops it.\n");
		return false;
	}
	apply_and_report(bus, "Commit");
	return true;
}

// Capture every position in turn (asking the operator to turn the part before
// each), compute with `method`, then offer to commit.
void run_flow(context &ctx, const cal_options &o, const std::vector<std::string> &positions,
	      const std::string &method, bool fresh)
{
	bus_client bus(o.bus);
	if (fresh)
		bus.call(calibration_interface, "Reset", [](sd_bus_message *m) {
			check(sd_bus_message_append(m, "b", 0), "Failed to append");
		});
	auto captures = nlohmann::json::array();
	for (std::size_t i = 0; i < positions.size(); ++i) {
		const auto &p = positions[i];
		std::fprintf(stderr, "[%zu/%zu] ", i + 1, positions.size());
		wait_for_enter(instruction(p), o.yes);
		auto r = capture(bus, p, o.samples);
		print_capture(r);
		captures.push_back(std::move(r));
	}
	if (method.empty()) {
		if (ctx.json)
			print_json({{"captures", captures}});
		return;
	}
	const auto cal = call_string(bus, "Compute", [&](sd_bus_message *m) {
		check(sd_bus_message_append(m, "s", method.c_str()), "Failed to append");
	});
	if (!ctx.json)
		print_summary(cal);
	const bool committed = maybe_commit(bus, o);
	if (ctx.json) {
		const auto parsed = nlohmann::json::parse(cal, nullptr, false);
		print_json({{"captures", captures},
			    {"calibration", parsed.is_discarded() ? nlohmann::json(cal) : parsed},
			    {"committed", committed}});
	}
}

std::vector<std::string> flip_positions(const std::string &axes)
{
	std::vector<std::string> out;
	std::string seen;
	for (char c : axes) {
		c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
		if (c == ',' || c == ' ')
			continue;
		if (c != 'x' && c != 'y' && c != 'z')
			throw usage_error("flip: axes are x, y and z (e.g. 'xy'), not '" + axes + "'");
		if (seen.find(c) != std::string::npos)
			continue;
		seen += c;
		out.push_back(std::string("+") + c);
		out.push_back(std::string("-") + c);
	}
	if (out.empty())
		throw usage_error("flip: name the axes to calibrate, e.g. 'tiltctl cal flip xy'");
	return out;
}

std::vector<std::string> split_positions(const std::string &list)
{
	std::vector<std::string> out;
	std::stringstream ss(list);
	for (std::string p; std::getline(ss, p, ',');)
		if (!p.empty())
			out.push_back(p);
	if (out.empty())
		throw usage_error("--positions: give at least one position, e.g. level or +x,-x");
	return out;
}

// The temperatures the kept captures were taken at, merged within 2 °C.
std::vector<double> capture_temperatures(bus_client &bus)
{
	std::vector<double> temps;
	for (const auto &c : bus.property(calibration_interface, "Captures"))
		if (c.is_array() && c.size() >= 3 && c[2].is_number())
			temps.push_back(c[2].get<double>());
	std::sort(temps.begin(), temps.end());
	std::vector<double> merged;
	for (double t : temps)
		if (merged.empty() || t - merged.back() > 2.0)
			merged.push_back(t);
	return merged;
}

void cmd_temperature(context &ctx, const cal_options &o, const std::string &positions,
		     bool finish)
{
	run_flow(ctx, o, split_positions(positions), "", false);
	bus_client bus(o.bus);
	const auto temps = capture_temperatures(bus);
	std::string list;
	for (double t : temps) {
		std::array<char, 16> b{};
		std::snprintf(b.data(), b.size(), "%.1f", t);
		list += (list.empty() ? "" : ", ") + std::string(b.data());
	}
	std::fprintf(stderr, "captures at %zu temperature(s): %s °C\n", temps.size(), list.c_str());
	if (!finish) {
		std::fprintf(stderr, "Run this again at the next chamber temperature (ambient, hot, "
				     "cold); add --finish to the last run to compute.\n");
		return;
	}
	const auto cal = call_string(bus, "Compute", [](sd_bus_message *m) {
		check(sd_bus_message_append(m, "s", "auto"), "Failed to append");
	});
	print_calibration(cal, ctx.json);
	maybe_commit(bus, o);
}

template <class Fn>
void on_run(CLI::App *cmd, context &ctx, Fn fn)
{
	cmd->callback([&ctx, fn] { run_online(ctx, fn); });
}

} // namespace

void add_calibration_commands(CLI::App &app, context &ctx)
{
	auto *cal = app.add_subcommand("cal", "Calibrate through tiltd (root or group tilt)");
	cal->require_subcommand(1);

	{
		auto *c = cal->add_subcommand("flip", "Two-point ±1g calibration of AXES: offset and "
						      "gain; the planner needs every axis of the part "
						      "(xy on an ADXC1500, xyz on an ADXC1501)");
		auto o = std::make_shared<cal_options>();
		auto axes = std::make_shared<std::string>();
		c->add_option("AXES", *axes, "Axes to flip")->required();
		add_common(*c, *o, true);
		c->add_flag("--no-commit", o->no_commit, "Leave the result pending");
		on_run(c, ctx, [&ctx, o, axes] {
			run_flow(ctx, *o, flip_positions(*axes), "flip", true);
		});
	}
	{
		auto *c = cal->add_subcommand("zero", "Single-point 0 g offset: the part level");
		auto o = std::make_shared<cal_options>();
		add_common(*c, *o, true);
		c->add_flag("--no-commit", o->no_commit, "Leave the result pending");
		on_run(c, ctx, [&ctx, o] { run_flow(ctx, *o, {"level"}, "zero", true); });
	}
	{
		auto *c = cal->add_subcommand("six-position", "Offset, gain and cross-axis from "
							      "the six ±axis orientations");
		auto o = std::make_shared<cal_options>();
		add_common(*c, *o, true);
		c->add_flag("--no-commit", o->no_commit, "Leave the result pending");
		on_run(c, ctx, [&ctx, o] {
			run_flow(ctx, *o, {"+x", "-x", "+y", "-y", "+z", "-z"}, "six-position", true);
		});
	}
	{
		auto *c = cal->add_subcommand(
			"temperature", "Capture at the current chamber temperature; run at "
				       "ambient, hot and cold, --finish on the last run");
		auto o = std::make_shared<cal_options>();
		auto positions = std::make_shared<std::string>("level");
		auto finish = std::make_shared<bool>(false);
		add_common(*c, *o, true);
		c->add_option("--positions", *positions,
			      "Positions captured at this temperature (e.g. level or +x,-x,+y,-y)")
			->capture_default_str();
		c->add_flag("--finish", *finish, "Compute (auto) from all temperatures and commit");
		c->add_flag("--no-commit", o->no_commit, "With --finish: leave the result pending");
		on_run(c, ctx, [&ctx, o, positions, finish] {
			cmd_temperature(ctx, *o, *positions, *finish);
		});
	}
	{
		auto *c = cal->add_subcommand("capture", "Capture one POSITION: level, ±x, ±y, ±z, "
							 "angle:DEG");
		auto o = std::make_shared<cal_options>();
		auto position = std::make_shared<std::string>();
		c->add_option("POSITION", *position, "Where the part is")->required();
		add_common(*c, *o, true);
		on_run(c, ctx, [&ctx, o, position] {
			bus_client bus(o->bus);
			const auto r = capture(bus, *position, o->samples);
			if (ctx.json)
				print_json(r);
			else
				print_capture(r);
		});
	}
	{
		auto *c = cal->add_subcommand("compute", "Fit a calibration from the captures "
							 "(pending until commit)");
		auto o = std::make_shared<cal_options>();
		auto method = std::make_shared<std::string>("auto");
		c->add_option("METHOD", *method, "auto, zero, flip or six-position")
			->capture_default_str();
		add_bus_options(*c, o->bus);
		on_run(c, ctx, [&ctx, o, method] {
			bus_client bus(o->bus);
			print_calibration(call_string(bus, "Compute",
						      [&](sd_bus_message *m) {
							      check(sd_bus_message_append(
									    m, "s", method->c_str()),
								    "Failed to append");
						      }),
					  ctx.json);
		});
	}
	{
		auto *c = cal->add_subcommand("commit", "Store and apply the pending calibration");
		auto o = std::make_shared<cal_options>();
		add_bus_options(*c, o->bus);
		on_run(c, ctx, [o] {
			bus_client bus(o->bus);
			apply_and_report(bus, "Commit");
		});
	}
	{
		auto *c = cal->add_subcommand("reset", "Drop the captures and the pending "
						       "calibration");
		auto o = std::make_shared<cal_options>();
		auto factory = std::make_shared<bool>(false);
		add_common(*c, *o, false);
		c->add_flag("--factory", *factory, "Also delete the stored calibration");
		on_run(c, ctx, [o, factory] {
			if (*factory && !confirm("Delete the stored calibration and run uncalibrated?",
						 o->yes))
				throw prompt_cancelled("nothing was reset");
			bus_client bus(o->bus);
			auto args = [&](sd_bus_message *m) {
				check(sd_bus_message_append(m, "b", *factory ? 1 : 0),
				      "Failed to append");
			};
			if (*factory)
				apply_and_report(bus, "Reset", args);
			else
				bus.call(calibration_interface, "Reset", args);
		});
	}
	{
		auto *c = cal->add_subcommand("inspect", "Show the pending (or active) calibration");
		auto o = std::make_shared<cal_options>();
		add_bus_options(*c, o->bus);
		on_run(c, ctx, [&ctx, o] {
			bus_client bus(o->bus);
			print_calibration(call_string(bus, "Inspect"), ctx.json);
		});
	}
	{
		auto *c = cal->add_subcommand("cancel", "Cancel a capture in progress");
		auto o = std::make_shared<cal_options>();
		add_bus_options(*c, o->bus);
		on_run(c, ctx, [o] {
			bus_client bus(o->bus);
			bus.call(calibration_interface, "CancelCapture");
		});
	}
	{
		auto *c = app.add_subcommand("export", "Write tiltd's active calibration (store "
						       "file, JSON) to FILE or stdout");
		auto o = std::make_shared<cal_options>();
		auto file = std::make_shared<std::string>();
		c->add_option("FILE", *file, "Output file; - or none: stdout");
		add_bus_options(*c, o->bus);
		on_run(c, ctx, [o, file] {
			const bool to_stdout = file->empty() || *file == "-";
			// A FIFO or device as FILE is refused before tiltd is asked.
			if (!to_stdout)
				tilt::check_replaceable(*file);
			bus_client bus(o->bus);
			auto text = call_string(bus, "Export");
			if (to_stdout) {
				std::printf("%s\n", text.c_str());
			} else {
				if (text.empty() || text.back() != '\n')
					text += '\n';
				tilt::write_file_atomically(*file, text);
				std::fprintf(stderr, "exported to %s\n", file->c_str());
			}
		});
	}
	{
		auto *c = app.add_subcommand("import", "Load a calibration store file into tiltd "
						       "(validated, then committed after asking)");
		auto o = std::make_shared<cal_options>();
		auto file = std::make_shared<std::string>();
		c->add_option("FILE", *file, "A file written by 'tiltctl export'")->required();
		add_common(*c, *o, false);
		c->add_flag("--no-commit", o->no_commit, "Leave the import pending");
		on_run(c, ctx, [o, file] {
			const auto text = tilt::read_file(*file, tilt::max_calibration_bytes);
			bus_client bus(o->bus);
			bus.call(calibration_interface, "Import", [&](sd_bus_message *m) {
				check(sd_bus_message_append(m, "s", text.c_str()), "Failed to append");
			});
			maybe_commit(bus, *o);
		});
	}
}

} // namespace tiltctl
