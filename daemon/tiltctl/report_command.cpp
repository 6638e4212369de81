// SPDX-License-Identifier: MIT
// tiltctl report: a calibration (and its captures, and replays of known angles) →
// one self-contained HTML report, written atomically.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "offline_commands.hpp"
#include "offline_support.hpp"
#include "report_data.hpp"
#include "report_page.hpp"
#include "tilt/atomic_file.hpp"
#include "tilt/error.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/read_file.hpp"
#include "tilt/store.hpp"

namespace tiltctl {

namespace {

struct report_options {
	std::string calibration;
	std::vector<std::string> captures;
	std::string output;
	std::string chart_js = default_chart_js;
	std::size_t average = 100;
};

// Chart.js 3.9.1's chart.min.js is 195 KiB.
constexpr std::size_t max_library_bytes = std::size_t{8} << 20;

std::string read_plotting_library(const std::string &path)
{
	try {
		return tilt::read_file(path, max_library_bytes);
	} catch (const tilt::file_error &e) {
		throw tilt::error(std::string("the plotting library is not readable: ") + e.what() +
				  (path == default_chart_js ? " (install Debian's libjs-chart.js)" : ""));
	}
}

void run_report(const report_options &o, context &ctx)
{
	if (o.output.empty())
		throw usage_error("report needs -o FILE: where to write the HTML report");
	tilt::check_replaceable(o.output);
	report_inputs in;
	in.calibration_path = o.calibration;
	in.captures = o.captures;
	in.average = o.average;
	// A file that is not a valid calibration is a bad argument, not a failed run:
	// inspection only (no part to check it against yet; the captures are checked).
	try {
		in.cal = tilt::from_json_text(tilt::read_file(o.calibration, tilt::max_calibration_bytes),
					      std::nullopt, o.calibration);
	} catch (const tilt::store_error &e) {
		throw usage_error(o.calibration + " is not a usable calibration: " + e.what());
	} catch (const tilt::file_error &e) {
		throw usage_error(e.what());
	}
	const std::string library = read_plotting_library(o.chart_js);
	const nlohmann::json report = build_report(in);
	tilt::write_file_atomically(o.output, render_report_page(report, library));

	const std::size_t readings = report["errors"].is_null() ? 0 : report["errors"]["readings"].get<std::size_t>();
	if (ctx.json) {
		print_offline_json({{"file", o.output},
				    {"model", in.cal.model},
				    {"serial", in.cal.serial},
				    {"steps", tilt::steps_to_string(in.cal.steps)},
				    {"captures", report["captures"].size()},
				    {"readings", readings}});
		return;
	}
	std::printf("report of %s%s%s (%s) from %zu captures%s written to %s\n", in.cal.model.c_str(),
		    in.cal.serial.empty() ? "" : " ", in.cal.serial.c_str(),
		    tilt::steps_to_string(in.cal.steps).c_str(), report["captures"].size(),
		    readings ? (", " + std::to_string(readings) + " replayed readings,").c_str() : ",",
		    o.output.c_str());
}

} // namespace

void add_report_command(CLI::App &app, context &ctx)
{
	auto o = std::make_shared<report_options>();
	auto *cmd = app.add_subcommand("report",
				       "Write a self-contained HTML calibration report: the part, the "
				       "method, offset and gain over temperature, linearity, the error "
				       "budget and, from captures of known angles, the errors beside "
				       "the Accuracy claimed");
	cmd->add_option("calibration", o->calibration, "Calibration file (tiltctl calibrate, export)")
		->required()
		->check(CLI::ExistingFile);
	cmd->add_option("captures", o->captures,
			"Capture files: calibration captures ('# position=') give the points of "
			"the fits; captures of known angles ('# pitch_deg=', '# roll_deg=') are "
			"replayed for the error histogram")
		->check(CLI::ExistingFile);
	cmd->add_option("-o,--output", o->output, "HTML file to write");
	cmd->add_option("--average", o->average, "Samples averaged per replayed reading")
		->capture_default_str()
		->check(CLI::Range(std::size_t{1}, tilt::max_average_n));
	cmd->add_option("--chart-js", o->chart_js, "The Chart.js library to inline (minified)")
		->capture_default_str();
	refuse_options_as_values(*cmd);
	cmd->callback([o, &ctx, cmd] {
		refuse_empty_values(*cmd);
		run_report(*o, ctx);
	});
}

} // namespace tiltctl
