// SPDX-License-Identifier: MIT
// The CSV capture reader (tiltctl replay, the replay backend): any bytes either
// read as samples or are refused with csv_error; what was read is finite, rises
// strictly in time, and reads back identically after the writer wrote it.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "tilt/capture_file.hpp"
#include "tilt/error.hpp"

namespace {

bool same(const tilt::sample &a, const tilt::sample &b)
{
	return a.time == b.time && a.accel_axes == b.accel_axes && a.accel == b.accel &&
	       a.yaw_rate == b.yaw_rate && a.temperature == b.temperature;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	std::istringstream in(std::string(reinterpret_cast<const char *>(data), size));
	std::vector<tilt::sample> rows;
	unsigned axes = 3;
	bool gyro = true;
	bool temp = true;
	try {
		tilt::capture_reader r(in, "fuzz.csv");
		tilt::sample s;
		while (r.next(s)) {
			FUZZ_CHECK(std::isfinite(s.accel[0].value()) && std::isfinite(s.accel[1].value()) &&
				   std::isfinite(s.accel[2].value()) && std::isfinite(s.yaw_rate.value()) &&
				   std::isfinite(s.temperature.value()));
			FUZZ_CHECK(s.accel_axes == 2 || s.accel_axes == 3);
			FUZZ_CHECK(rows.empty() || s.time > rows.back().time);
			rows.push_back(s);
		}
		axes = r.accel_axes();
		gyro = r.has_gyro();
		temp = r.has_temperature();
	} catch (const tilt::csv_error &e) {
		FUZZ_CHECK_MESSAGE(e.what()); // refused, with a clean message
		return 0;
	}

	// What was accepted survives the writer and the reader again, bit for bit.
	std::ostringstream out;
	tilt::capture_writer w(out, tilt::capture_metadata{}, axes, gyro, temp);
	for (const auto &s : rows)
		w.write(s);
	w.close();
	std::istringstream back(out.str());
	tilt::capture_reader r2(back, "written.csv");
	tilt::sample s;
	std::size_t i = 0;
	while (r2.next(s)) {
		FUZZ_CHECK(i < rows.size() && same(s, rows[i]));
		++i;
	}
	FUZZ_CHECK(i == rows.size());
	return 0;
}
