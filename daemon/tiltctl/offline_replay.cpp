// SPDX-License-Identifier: MIT
// tiltctl replay: a capture through tilt::pipeline (the code tiltd runs), with or
// without a calibration, to CSV readings; --summary prints the last reading and,
// when the capture's metadata knows the true angles, its error.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "offline_commands.hpp"
#include "offline_support.hpp"
#include "offline_track_state.hpp"
#include "tilt/atomic_file.hpp"
#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"
#include "tilt/message_text.hpp"
#include "tilt/mount.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/replay_backend.hpp"
#include "tilt/store.hpp"

namespace tiltctl {

namespace {

struct replay_options {
	std::string capture;
	std::string calibration;
	std::string output;
	std::size_t average = 100;
	std::string mode = "running";
	std::size_t every = 0;
	std::string mount;
	bool summary = false;
	std::string track_state;
};

// Where the rows go: stdout as they come, or a file that is replaced only once
// the replay has succeeded (a failing replay leaves FILE as it was). Either way
// a write error (a full disk) is an error, not a success.
class row_output {
public:
	explicit row_output(const std::string &path)
	{
		if (path.empty() || path == "-")
			return;
		file_ = std::make_unique<tilt::atomic_file>(path);
	}

	void put(std::string_view text)
	{
		if (file_)
			file_->write(text);
		else if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size())
			throw tilt::error("writing stdout failed: " + tilt::errno_text(errno));
	}

	void close()
	{
		if (file_)
			file_->commit();
		else if (std::fflush(stdout) != 0 || std::ferror(stdout))
			throw tilt::error("writing stdout failed: " + tilt::errno_text(errno));
	}

private:
	std::unique_ptr<tilt::atomic_file> file_;
};

void write_row(row_output &out, const tilt::reading &r)
{
	char buf[160];
	const int n = std::snprintf(buf, sizeof(buf), "%.9f,%.5f,%.5f,%.4f,%.3f,%d\n",
				    static_cast<double>(r.time.count()) * 1e-9, r.pitch.value(),
				    r.roll.value(), r.accuracy.value(), r.temperature.value(),
				    r.stationary ? 1 : 0);
	out.put(std::string_view(buf, n > 0 ? std::min(static_cast<std::size_t>(n), sizeof(buf) - 1) : 0));
}

void print_summary(const tilt::reading &r, const tilt::replay_backend &src,
		   const tilt::pipeline &p, const replay_tracking *tracking, context &ctx)
{
	const auto &meta = src.metadata();
	const auto true_pitch = metadata_number(meta, "pitch_deg");
	const auto true_roll = metadata_number(meta, "roll_deg");
	const auto &cal = p.current_calibration();
	const bool has_temperature = src.info().has_temperature;
	if (ctx.json) {
		nlohmann::json doc{{"capture", src.info().description},
				   {"calibration", tilt::steps_to_string(cal.steps)},
				   {"samples", p.samples()},
				   {"averaged", r.averaged},
				   {"pitch_deg", r.pitch.value()},
				   {"roll_deg", r.roll.value()},
				   {"accuracy_deg", r.accuracy.value()},
				   {"temperature_c", has_temperature ? nlohmann::json(r.temperature.value())
								     : nlohmann::json(nullptr)},
				   {"stationary", r.stationary},
				   {"rejected", p.rejected()}};
		if (true_pitch)
			doc["pitch_error_deg"] = r.pitch.value() - *true_pitch;
		if (true_roll)
			doc["roll_error_deg"] = r.roll.value() - *true_roll;
		if (tracking)
			doc["offset_tracking"] = tracking->summary_json(r.temperature);
		print_offline_json(doc);
		return;
	}
	char temp[32] = "no temperature";
	if (has_temperature)
		std::snprintf(temp, sizeof temp, "%.1f °C", r.temperature.value());
	std::printf("%s, %s: pitch %+.3f°, roll %+.3f° ±%.3f° (mean of %zu samples, %s%s)\n",
		    src.info().description.c_str(), tilt::steps_to_string(cal.steps).c_str(),
		    r.pitch.value(), r.roll.value(), r.accuracy.value(), r.averaged, temp,
		    r.stationary ? "" : ", moving");
	if (p.rejected() > 0)
		std::printf("  %llu samples beyond the part's range rejected\n",
			    static_cast<unsigned long long>(p.rejected()));
	if (true_pitch && true_roll)
		std::printf("  true pitch %+.3f°, roll %+.3f°: error %+.3f°, %+.3f°\n", *true_pitch,
			    *true_roll, r.pitch.value() - *true_pitch, r.roll.value() - *true_roll);
	if (tracking)
		tracking->print_summary(r.temperature);
}

void run_replay(const replay_options &o, context &ctx)
{
	tilt::pipeline_config cfg;
	cfg.average_n = o.average;
	if (o.mode == "running")
		cfg.mode = tilt::averaging_mode::running;
	else if (o.mode == "block")
		cfg.mode = tilt::averaging_mode::block;
	else
		throw usage_error("--mode must be running or block, not " + tilt::quoted_text(o.mode));
	if (!o.mount.empty()) {
		try {
			cfg.mount = tilt::parse_mount_matrix(o.mount);
		} catch (const tilt::error &e) {
			throw usage_error(std::string("--mount: ") + e.what());
		}
	}
	const std::size_t every = o.every ? o.every
					  : (cfg.mode == tilt::averaging_mode::running ? o.average : 1);

	tilt::replay_backend src(o.capture);
	tilt::calibration cal;
	// What the Accuracy may assume: the calibration proven this part's (the one
	// rule of tilt/part_identity.hpp says match), or no calibration at all.
	bool part_identified = true;
	if (!o.calibration.empty()) {
		// The capture says which part it is (or nothing: an unidentified part); a
		// calibration of another part is refused (tilt/part_identity.hpp).
		const tilt::part_identity part = tilt::identity_of(src.info());
		cal = tilt::load_calibration(o.calibration, part);
		const auto who = tilt::check_part_identity(tilt::identity_of(cal), part);
		if (who.verdict == tilt::identity_verdict::unverifiable)
			std::fprintf(stderr, "tiltctl: warning: %s: %s\n", o.calibration.c_str(),
				     who.reason.c_str());
		part_identified = !cal.calibrated() || who.verdict == tilt::identity_verdict::match;
		if (cal.accel_axes != src.info().accel_axes)
			throw tilt::store_error(o.calibration + ": calibration of a " +
						std::to_string(cal.accel_axes) + "-axis part, capture of a " +
						std::to_string(src.info().accel_axes) + "-axis one");
		// Temperature compensation needs the temperature: evaluated at a 25 °C
		// nobody measured it would be a silent guess.
		if (!src.info().has_temperature &&
		    (cal.steps & (tilt::step_temp_offset | tilt::step_temp_gain)))
			throw tilt::error(o.capture + ": the capture has no temperatures (temp_c is "
						      "empty), but the calibration " + o.calibration +
					  " compensates temperature (" +
					  tilt::steps_to_string(cal.steps) +
					  "): replay a capture with temperatures");
	}
	cfg.temperature_measured = src.info().has_temperature;
	cfg.part_identified = part_identified;
	tilt::pipeline p(cfg, cal);
	std::unique_ptr<replay_tracking> tracking;
	if (!o.track_state.empty()) {
		if (o.calibration.empty())
			throw usage_error("--track-state needs a calibration (-c): the tracker follows "
					  "the offset a calibration leaves");
		tracking = std::make_unique<replay_tracking>(o.track_state, src.info().model,
							     src.info().serial, cal, p);
	}

	const bool rows = !o.summary && !ctx.json ? true : !o.output.empty();
	std::unique_ptr<row_output> out;
	if (rows) {
		out = std::make_unique<row_output>(o.output);
		out->put("time_s,pitch_deg,roll_deg,accuracy_deg,temp_c,stationary\n");
	}
	std::size_t ready = 0;
	const tilt::sample_sink sink = [&](const tilt::sample &s) {
		const bool full = p.push(s);
		if (tracking)
			tracking->observe(s, p);
		if (full && out && ready++ % every == 0)
			write_row(*out, p.current_reading());
	};
	while (src.read(sink, 4096) == tilt::read_status::ok) {
	}
	if (p.samples() == 0)
		throw tilt::csv_error(o.capture + ": the capture holds no samples");
	if (tracking)
		tracking->finish(p);
	if (out)
		out->close();
	if (o.summary || ctx.json)
		print_summary(p.current_reading(), src, p, tracking.get(), ctx);
}

} // namespace

void add_replay_command(CLI::App &app, context &ctx)
{
	auto o = std::make_shared<replay_options>();
	auto *cmd = app.add_subcommand("replay",
				       "Run a capture through the pipeline (calibration, averaging, "
				       "inclination, accuracy) and write the readings as CSV");
	cmd->add_option("capture", o->capture, "Capture CSV file")->required()->check(CLI::ExistingFile);
	cmd->add_option("-c,--calibration", o->calibration,
			"Calibration file (tiltctl calibrate); none: uncalibrated");
	cmd->add_option("-o,--output", o->output, "CSV file of readings (default stdout)");
	// The running mean keeps its window: 10^5 samples (tiltd's largest
	// averaging) is 2.4 MB, where 2^32 - 1 would be 100 GB.
	cmd->add_option("--average", o->average, "Samples averaged per reading")
		->capture_default_str()
		->check(CLI::Range(std::size_t{1}, tilt::max_average_n));
	cmd->add_option("--mode", o->mode, "running (every sample) or block (every --average)")
		->capture_default_str();
	cmd->add_option("--every", o->every,
			"Write every Nth reading (default: one per --average samples)")
		->check(CLI::Range(std::size_t{1}, std::size_t{1000000000}));
	cmd->add_option("--mount", o->mount, "Mount matrix \"a,b,c; d,e,f; g,h,i\" (sensor → vehicle)");
	cmd->add_flag("--summary", o->summary,
		      "Print the last reading (and its error when the capture knows the true "
		      "angles) instead of the rows; with -o the rows still go to the file");
	cmd->add_option("--track-state", o->track_state,
			"In-service offset tracking: load FILE if it exists, track over the capture "
			"(needs -c), write FILE back; replays in sequence are one service life");
	refuse_options_as_values(*cmd);
	cmd->callback([o, &ctx, cmd] {
		refuse_empty_values(*cmd);
		run_replay(*o, ctx);
	});
}

} // namespace tiltctl
