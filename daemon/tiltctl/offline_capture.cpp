// SPDX-License-Identifier: MIT
#include "offline_capture.hpp"

#include <vector>

#include "tilt/capture_file.hpp"
#include "tilt/error.hpp"
#include "tilt/orientation_check.hpp"

namespace tiltctl {

namespace {

void agree(std::string &known, const std::string &found, const char *what, const std::string &path)
{
	if (found.empty())
		return;
	if (known.empty()) {
		known = found;
		return;
	}
	if (known != found)
		throw tilt::calibration_error(path + ": capture of " + what + " '" + found +
					      "', but the calibration is for " + what + " '" +
					      known + "': every capture must come from the same part");
}

} // namespace

tilt::capture_result reduce_capture_file(const std::string &path, const std::string &position,
					 std::size_t samples, part_of_captures &part)
{
	tilt::capture_reader reader(path);
	std::vector<tilt::sample> rows;
	for (tilt::sample s; reader.next(s);)
		rows.push_back(s);
	const tilt::capture_metadata &meta = reader.metadata();
	const std::string where_text = position.empty() ? meta.position : position;
	if (where_text.empty())
		throw tilt::calibration_error(path + ": the file names no position (no '# position=' "
						     "line): give --position for it");
	tilt::position where;
	try {
		where = tilt::parse_position(where_text);
	} catch (const tilt::calibration_error &e) {
		throw tilt::calibration_error(path + ": " + e.what());
	}
	if (rows.empty())
		throw tilt::calibration_error(path + ": the capture holds no samples");

	agree(part.model, meta.model, "model", path);
	agree(part.serial, meta.serial, "serial", path);
	const unsigned axes = rows.front().accel_axes;
	if (part.accel_axes == 0)
		part.accel_axes = axes;
	else if (part.accel_axes != axes)
		throw tilt::calibration_error(path + ": a " + std::to_string(axes) +
					      "-axis capture among " +
					      std::to_string(part.accel_axes) + "-axis ones");
	if ((part.model == "adxc1500" && axes != 2) || (part.model == "adxc1501" && axes != 3))
		throw tilt::calibration_error(path + ": " + std::to_string(axes) +
					      "-axis capture, but an " + part.model + " has " +
					      (part.model == "adxc1500" ? "2" : "3") + " axes");

	const std::size_t n = samples ? samples : rows.size();
	if (n > rows.size())
		throw tilt::calibration_error(path + ": --samples " + std::to_string(n) +
					      " but the file holds " + std::to_string(rows.size()) +
					      " rows");
	tilt::orientation_capture cap(where, n);
	for (const auto &s : rows) {
		cap.push(s);
		if (cap.finished())
			break;
	}
	if (cap.state() == tilt::capture_state::failed)
		throw tilt::calibration_error(path + ": " + cap.failure());
	if (cap.state() != tilt::capture_state::done)
		throw tilt::calibration_error(
			path + ": only " + std::to_string(cap.progress().done) + " of " +
			std::to_string(n) + " samples needed were stationary (the part moved " +
			std::to_string(cap.progress().restarts) + " times" +
			(cap.progress().rejected ? ", " + std::to_string(cap.progress().rejected) +
							   " samples were beyond the part's range"
						 : std::string()) +
			"): capture again, or pass a smaller --samples");
	tilt::capture_result r = cap.result();
	// A file without temp_c: the 25 °C in its samples is a placeholder.
	r.temperature_known = reader.has_temperature();
	try {
		tilt::check_orientation(r, axes);
	} catch (const tilt::implausible_capture_error &e) {
		throw tilt::implausible_capture_error(path + ": " + e.what());
	}
	return r;
}

} // namespace tiltctl
