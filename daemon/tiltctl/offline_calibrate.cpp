// SPDX-License-Identifier: MIT
// tiltctl calibrate: capture files → the calibration file, through the same
// reduction (orientation_capture) and planner (calibrate) that tiltd uses.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "offline_capture.hpp"
#include "offline_commands.hpp"
#include "offline_support.hpp"
#include "tilt/atomic_file.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/error.hpp"
#include "tilt/store.hpp"

namespace tiltctl {

namespace {

struct calibrate_options {
	std::vector<std::string> files;
	std::vector<std::string> positions;
	std::string method = "auto";
	std::string model;
	std::string serial;
	std::size_t samples = 0;
	std::string output;
	std::string created;
};

constexpr const char *axis_names[] = {"x", "y", "z"};

nlohmann::json poly_json(const tilt::quadratic &q)
{
	return {{"a", q.a}, {"b", q.b}, {"c", q.c}};
}

void print_summary(const tilt::calibration &cal, const std::vector<tilt::capture_result> &caps,
		   const std::string &output, context &ctx)
{
	if (ctx.json) {
		nlohmann::json axes = nlohmann::json::object();
		for (unsigned i = 0; i < cal.accel_axes; ++i) {
			nlohmann::json residuals = nlohmann::json::array();
			for (const auto &p : cal.residuals[i])
				residuals.push_back({{"expected_g", p.expected.value()},
						     {"rms_mg", p.rms.value()}});
			axes[axis_names[i]] = {{"offset_g", poly_json(cal.axis[i].offset)},
					       {"gain", poly_json(cal.axis[i].gain)},
					       {"k2", cal.axis[i].k2},
					       {"k3", cal.axis[i].k3},
					       {"residuals", residuals}};
		}
		std::vector<double> points;
		for (const auto &t : cal.temperature_points)
			points.push_back(t.value());
		print_offline_json({{"file", output},
				    {"model", cal.model},
				    {"serial", cal.serial},
				    {"steps", tilt::steps_to_string(cal.steps)},
				    {"captures", caps.size()},
				    {"reference_temperature_c", cal.reference_temperature.value()},
				    {"temperature_points_c", points},
				    {"axes", axes},
				    {"residual_rms_mg", cal.residual_rms.value()}});
		return;
	}
	std::printf("calibration of %s%s%s from %zu captures: %s\n", cal.model.c_str(),
		    cal.serial.empty() ? "" : " ", cal.serial.c_str(), caps.size(),
		    tilt::steps_to_string(cal.steps).c_str());
	if (cal.temperature_points.empty()) {
		// Captures without temp_c: no temperature was measured, and 25 °C is only
		// the origin of the (constant) polynomials.
		std::printf("  temperature not measured (no temp_c): Accuracy takes the full drift\n");
	} else {
		std::printf("  reference %.2f °C, temperature points:", cal.reference_temperature.value());
		for (const auto &t : cal.temperature_points)
			std::printf(" %.2f", t.value());
		std::printf(" °C\n");
	}
	std::printf("  axis  offset (mg)  gain        tempco offset (mg/°C, mg/°C²)  tempco gain (ppm/°C)  k2        k3\n");
	for (unsigned i = 0; i < cal.accel_axes; ++i) {
		const auto &ax = cal.axis[i];
		std::printf("  %-4s  %+10.3f   %.6f    %+9.5f %+11.7f            %+10.3f            %+.2e %+.2e\n",
			    axis_names[i], 1000.0 * ax.offset.c, ax.gain.c, 1000.0 * ax.offset.b,
			    1000.0 * ax.offset.a, 1e6 * ax.gain.b, ax.k2, ax.k3);
	}
	if (cal.steps & tilt::step_six_position) {
		std::printf("  cross-axis:");
		for (unsigned i = 0; i < 3; ++i)
			std::printf(" [%+.5f %+.5f %+.5f]", cal.cross_axis[i][0], cal.cross_axis[i][1],
				    cal.cross_axis[i][2]);
		std::printf("\n");
	}
	// Where the fit left most: the point the Accuracy counts near such a reading.
	const tilt::residual_point *top = nullptr;
	unsigned top_axis = 0;
	for (unsigned i = 0; i < cal.accel_axes; ++i)
		for (const auto &p : cal.residuals[i])
			if (!top || p.rms.value() > top->rms.value()) {
				top = &p;
				top_axis = i;
			}
	std::printf("  residual %.3f mg rms", cal.residual_rms.value());
	if (top)
		std::printf("; most at %s = %+.3f g: %.3f mg", axis_names[top_axis],
			    top->expected.value(), top->rms.value());
	std::printf("\n");
	std::printf("written to %s\n", output.c_str());
}

void run_calibrate(const calibrate_options &o, context &ctx)
{
	if (o.output.empty())
		throw usage_error("calibrate needs -o FILE: where to write the calibration");
	// A directory, FIFO or device as FILE is refused before any work.
	tilt::check_replaceable(o.output);
	if (!o.positions.empty() && o.positions.size() != o.files.size())
		throw usage_error("--position was given " + std::to_string(o.positions.size()) +
				  " times for " + std::to_string(o.files.size()) +
				  " files: give it once per file, in the same order, or not at all");
	tilt::calibration_method method{};
	try {
		method = tilt::parse_calibration_method(o.method);
	} catch (const tilt::calibration_error &e) {
		throw usage_error(std::string("--method: ") + e.what());
	}
	if (!o.model.empty())
		(void)axes_of_model(o.model);
	for (const auto &pos : o.positions) {
		try {
			(void)tilt::parse_position(pos);
		} catch (const tilt::calibration_error &e) {
			throw usage_error(std::string("--position: ") + e.what());
		}
	}

	std::vector<tilt::capture_result> caps;
	part_of_captures part{o.model, o.serial};
	for (std::size_t i = 0; i < o.files.size(); ++i) {
		const std::string pos = o.positions.empty() ? std::string() : o.positions[i];
		caps.push_back(reduce_capture_file(o.files[i], pos, o.samples, part));
	}

	tilt::calibrate_options opts;
	opts.method = method;
	opts.model = part.model;
	opts.serial = part.serial;
	opts.accel_axes = part.accel_axes;
	opts.created = o.created;
	const tilt::calibration cal = tilt::calibrate(caps, opts);
	tilt::save_calibration(o.output, cal);
	print_summary(cal, caps, o.output, ctx);
}

} // namespace

// A day at 1 kHz; a negative number would wrap to 2^64 - 1 in the std::size_t.
constexpr std::size_t max_samples = 100000000;

void add_calibrate_command(CLI::App &app, context &ctx)
{
	auto o = std::make_shared<calibrate_options>();
	auto *cmd = app.add_subcommand("calibrate",
				       "Compute a calibration from capture files (each names its "
				       "position in its metadata, or use --position per file) and "
				       "write it atomically");
	cmd->add_option("files", o->files, "Capture CSV files (tiltctl simulate, tiltd)")
		->required()
		->check(CLI::ExistingFile);
	cmd->add_option("--position", o->positions,
			"Position of each file, in order (level, ±x, ±y, ±z, angle:DEG); "
			"overrides the files' metadata");
	cmd->add_option("--method", o->method, "auto, zero, flip or six-position")
		->capture_default_str();
	cmd->add_option("--model", o->model, "Expected model; files of another model are refused");
	cmd->add_option("--serial", o->serial, "Expected serial; files of another part are refused");
	cmd->add_option("--samples", o->samples,
			"Stationary samples to average per capture (default: every row)")
		->check(CLI::Range(std::size_t{1}, max_samples));
	cmd->add_option("-o,--output", o->output, "Calibration file to write");
	cmd->add_option("--created", o->created, "ISO 8601 time to store (default: now)");
	refuse_options_as_values(*cmd);
	cmd->callback([o, &ctx, cmd] {
		refuse_empty_values(*cmd);
		run_calibrate(*o, ctx);
	});
}

} // namespace tiltctl
