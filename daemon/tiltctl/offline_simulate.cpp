// SPDX-License-Identifier: MIT
// tiltctl simulate: captures of the simulated part (the dummy backend) as CSV,
// one file, or the whole set a calibration needs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "offline_commands.hpp"
#include "offline_support.hpp"
#include "tilt/capture.hpp"
#include "tilt/capture_file.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"

namespace tiltctl {

namespace {

struct simulate_options {
	std::string model = "adxc1501";
	std::uint64_t seed = 1;
	std::string position;
	double pitch = 0.0;
	double roll = 0.0;
	double temperature = 25.0;
	double temperature_ramp = 0.0;
	std::size_t samples = 1000;
	double rate = 1000.0;
	double vibration_g = 0.0;
	double vibration_hz = 30.0;
	bool ideal = false;
	std::string output;
	std::string set_dir;
	std::string set_temperatures = "25,85,-40";
	std::string set_angles = "-30,-20,-10,10,20,30";
	std::string set_roll_angles = "-30,-20,-10,10,20,30";
	CLI::Option *pitch_opt = nullptr;
	CLI::Option *roll_opt = nullptr;
};

// One capture: the part in one pose at one temperature.
struct capture_spec {
	std::optional<tilt::position> where; // a calibration position, or
	tilt::orientation pose{};            // pitch/roll
	double temperature = 25.0;
};

tilt::dummy_config make_config(const simulate_options &o, const capture_spec &c)
{
	tilt::dummy_config cfg;
	cfg.accel_axes = axes_of_model(o.model);
	cfg.seed = o.seed;
	if (o.ideal)
		cfg.errors = tilt::error_model::ideal();
	cfg.sample_rate_hz = o.rate;
	if (c.where)
		cfg.gravity = c.where->expected();
	else
		cfg.start = c.pose;
	cfg.temperature = tilt::celsius(c.temperature);
	cfg.temperature_ramp_c_per_min = o.temperature_ramp;
	for (auto &a : cfg.vib.amplitude)
		a = tilt::g_force(o.vibration_g);
	cfg.vib.frequency_hz = o.vibration_hz;
	// Sample k is at k/rate: `samples` of them end just before samples/rate.
	cfg.duration = std::chrono::nanoseconds(static_cast<std::int64_t>(
		std::ceil((static_cast<double>(o.samples) - 0.5) / o.rate * 1e9)));
	return cfg;
}

tilt::capture_metadata make_metadata(const simulate_options &o, const capture_spec &c,
				     const tilt::sensor_info &info)
{
	tilt::capture_metadata meta;
	meta.model = info.model;
	meta.serial = info.serial;
	meta.rate_hz = o.rate;
	tilt::orientation pose = c.pose;
	if (c.where) {
		meta.position = tilt::to_string(*c.where);
		if (c.where->where == tilt::position::kind::angle)
			pose = {c.where->angle, tilt::degrees(0.0)};
		else if (c.where->where == tilt::position::kind::roll)
			pose = {tilt::degrees(0.0), c.where->angle};
	} else if (c.pose.roll.value() == 0.0) {
		// A pure pitch (or, below, a pure roll) is also a known calibration position.
		meta.position = tilt::to_string(tilt::position{tilt::position::kind::angle, c.pose.pitch});
	} else if (c.pose.pitch.value() == 0.0 && std::fabs(c.pose.roll.value()) <= 90.0) {
		meta.position = tilt::to_string(tilt::position{tilt::position::kind::roll, c.pose.roll});
	}
	meta.extra.emplace_back("temperature_c", format_number(c.temperature));
	if (!c.where || c.where->tilted()) {
		meta.extra.emplace_back("pitch_deg", format_number(pose.pitch.value()));
		meta.extra.emplace_back("roll_deg", format_number(pose.roll.value()));
	}
	meta.extra.emplace_back("seed", std::to_string(o.seed));
	meta.extra.emplace_back("samples", std::to_string(o.samples));
	if (o.ideal)
		meta.extra.emplace_back("errors", "ideal");
	if (o.vibration_g != 0.0) {
		meta.extra.emplace_back("vibration_g", format_number(o.vibration_g));
		meta.extra.emplace_back("vibration_hz", format_number(o.vibration_hz));
	}
	meta.extra.emplace_back("source", info.description);
	return meta;
}

void write_capture(const simulate_options &o, const capture_spec &c, const std::string &path)
{
	tilt::dummy_backend sim(make_config(o, c));
	const auto meta = make_metadata(o, c, sim.info());
	const bool to_stdout = path == "-";
	std::unique_ptr<tilt::capture_writer> out =
		to_stdout ? std::make_unique<tilt::capture_writer>(std::cout, meta, sim.info().accel_axes)
			  : std::make_unique<tilt::capture_writer>(std::filesystem::path(path), meta,
								   sim.info().accel_axes);
	const tilt::sample_sink sink = [&out](const tilt::sample &s) { out->write(s); };
	while (sim.read(sink, 4096) == tilt::read_status::ok) {
	}
	out->close();
}

void check_common(const simulate_options &o)
{
	(void)axes_of_model(o.model);
	if (o.samples < 1)
		throw usage_error("--samples must be at least 1");
	require_range("--rate", o.rate, 1.0, 100000.0);
	require_range("--temperature", o.temperature, -40.0, 105.0);
	require_range("--temperature-ramp", o.temperature_ramp, -100.0, 100.0);
	require_range("--vibration", o.vibration_g, 0.0, 2.0);
	require_range("--vibration-hz", o.vibration_hz, 0.0, o.rate / 2.0);
	require_range("--pitch", o.pitch, -90.0, 90.0);
	require_range("--roll", o.roll, -180.0, 180.0);
}

tilt::position position_arg(const std::string &text)
{
	try {
		return tilt::parse_position(text);
	} catch (const tilt::calibration_error &e) {
		throw usage_error(std::string("--position: ") + e.what());
	}
}

std::string file_name(double temperature, const tilt::position &p)
{
	std::string pos = tilt::to_string(p);
	if (p.tilted()) {
		const double a = p.angle.value();
		pos = std::string(p.where == tilt::position::kind::roll ? "roll" : "angle") +
		      (a < 0 ? "" : "+") + format_number(a);
	}
	return "t" + format_number(temperature) + "_" + pos + ".csv";
}

// ±1 g on every axis (for a 3-axis part that is the six positions) at every
// temperature, and at the first one the captures for the linearity fit: tilted
// about y (angle:, x's nonlinearity) and about x (roll:, y's); z's comes from both.
void write_calibration_set(const simulate_options &o, context &ctx)
{
	const auto temps = parse_number_list(o.set_temperatures, "--temperatures");
	for (double t : temps)
		require_range("--temperatures", t, -40.0, 105.0);
	const auto angles = o.set_angles.empty() ? std::vector<double>{}
						 : parse_number_list(o.set_angles, "--angles");
	for (double a : angles)
		require_range("--angles", a, -89.0, 89.0);
	const auto rolls = o.set_roll_angles.empty()
				   ? std::vector<double>{}
				   : parse_number_list(o.set_roll_angles, "--roll-angles");
	for (double a : rolls)
		require_range("--roll-angles", a, -89.0, 89.0);

	const unsigned axes = axes_of_model(o.model);
	using k = tilt::position::kind;
	std::vector<tilt::position> flips{{k::x_up, {}}, {k::x_down, {}}, {k::y_up, {}}, {k::y_down, {}}};
	if (axes == 3) {
		flips.push_back({k::z_up, {}});
		flips.push_back({k::z_down, {}});
	} else {
		flips.push_back({k::level, {}});
	}

	std::error_code ec;
	std::filesystem::create_directories(o.set_dir, ec);
	if (ec)
		throw tilt::error("cannot create directory " + o.set_dir + ": " + ec.message());

	std::vector<std::string> written;
	for (std::size_t i = 0; i < temps.size(); ++i) {
		std::vector<tilt::position> here = flips;
		if (i == 0) {
			for (double a : angles)
				here.push_back({k::angle, tilt::degrees(a)});
			for (double a : rolls)
				here.push_back({k::roll, tilt::degrees(a)});
		}
		for (const auto &p : here) {
			const auto path = (std::filesystem::path(o.set_dir) / file_name(temps[i], p)).string();
			write_capture(o, {p, {}, temps[i]}, path);
			written.push_back(path);
		}
	}
	if (ctx.json) {
		print_offline_json({{"directory", o.set_dir}, {"files", written}, {"samples", o.samples}});
		return;
	}
	std::printf("wrote %zu captures of %zu samples to %s (%s, seed %llu)\n", written.size(),
		    o.samples, o.set_dir.c_str(), o.model.c_str(),
		    static_cast<unsigned long long>(o.seed));
}

void run_simulate(const simulate_options &o, context &ctx)
{
	check_common(o);
	if (!o.set_dir.empty()) {
		if (!o.output.empty() || !o.position.empty() || o.pitch_opt->count() || o.roll_opt->count())
			throw usage_error("--calibration-set writes its own files and positions; "
					  "do not combine it with -o, --position, --pitch or --roll");
		write_calibration_set(o, ctx);
		return;
	}
	if (o.output.empty())
		throw usage_error("simulate needs -o FILE (or -o - for stdout), or --calibration-set DIR");
	capture_spec c;
	c.temperature = o.temperature;
	if (!o.position.empty()) {
		if (o.pitch_opt->count() || o.roll_opt->count())
			throw usage_error("give either --position or --pitch/--roll, not both");
		c.where = position_arg(o.position);
	} else {
		c.pose = {tilt::degrees(o.pitch), tilt::degrees(o.roll)};
	}
	write_capture(o, c, o.output);
	if (ctx.json && o.output != "-")
		print_offline_json({{"files", {o.output}}, {"samples", o.samples}});
}

} // namespace

// 10^8 samples is a day at 1 kHz; a negative number would wrap to 2^64 - 1
// in the std::size_t and write for ever.
constexpr std::size_t max_samples = 100000000;

void add_simulate_command(CLI::App &app, context &ctx)
{
	auto o = std::make_shared<simulate_options>();
	auto *cmd = app.add_subcommand("simulate",
				       "Capture the simulated part (dummy backend) to CSV: one "
				       "position, or with --calibration-set every capture a "
				       "calibration needs");
	cmd->add_option("--model", o->model, "adxc1500 (2-axis) or adxc1501 (3-axis)")
		->capture_default_str();
	cmd->add_option("--seed", o->seed, "Which part of the population (and its noise)")
		->capture_default_str();
	cmd->add_option("--position", o->position,
			"level, +x, -x, +y, -y, +z, -z, angle:DEG (nose up about y; also "
			"pitch:DEG) or roll:DEG (left side up about x)");
	o->pitch_opt = cmd->add_option("--pitch", o->pitch, "Pitch in degrees (instead of --position)");
	o->roll_opt = cmd->add_option("--roll", o->roll, "Roll in degrees (instead of --position)");
	cmd->add_option("--temperature", o->temperature, "Die temperature, -40..105 °C")
		->capture_default_str();
	cmd->add_option("--temperature-ramp", o->temperature_ramp, "Temperature change, °C per minute");
	cmd->add_option("--samples", o->samples, "Samples per capture")
		->capture_default_str()
		->check(CLI::Range(std::size_t{1}, max_samples));
	cmd->add_option("--rate", o->rate, "Output data rate, Hz")->capture_default_str();
	cmd->add_option("--vibration", o->vibration_g, "Vibration amplitude on every axis, g");
	cmd->add_option("--vibration-hz", o->vibration_hz, "Vibration frequency, Hz")
		->capture_default_str();
	cmd->add_flag("--ideal", o->ideal, "A perfect part: no offset, gain error or noise");
	cmd->add_option("-o,--output", o->output, "CSV file to write, - for stdout");
	cmd->add_option("--calibration-set", o->set_dir,
			"Write the calibration captures into this directory: ±1 g per axis "
			"at every --temperatures point, --angles and --roll-angles captures "
			"at the first");
	cmd->add_option("--temperatures", o->set_temperatures,
			"Temperature points of --calibration-set, °C, first = reference")
		->capture_default_str();
	cmd->add_option("--angles", o->set_angles,
			"Angle captures (degrees nose up, about y) of --calibration-set for "
			"the linearity fit of x; empty for none")
		->capture_default_str();
	cmd->add_option("--roll-angles", o->set_roll_angles,
			"Roll captures (degrees left side up, about x) of --calibration-set "
			"for the linearity fit of y; empty for none")
		->capture_default_str();
	refuse_options_as_values(*cmd);
	cmd->callback([o, &ctx, cmd] {
		// An empty angle list is "no such captures"; any other empty value a slip.
		refuse_empty_values(*cmd, {"--angles", "--roll-angles"});
		run_simulate(*o, ctx);
	});
}

} // namespace tiltctl
