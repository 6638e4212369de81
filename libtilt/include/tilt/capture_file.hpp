// SPDX-License-Identifier: MIT
// Captures as CSV: what `tiltctl simulate` writes and the replay backend reads.
//
//   # model=adxc1501                 optional leading comment lines; "key=value"
//   # serial=sim-0000000000000001     ones are metadata, others free text
//   # position=+x
//   # rate_hz=1000
//   time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c
//   0.000000000,0.0012,-0.0005,0.9987,0.0125,25.012
//
// The header names every column with its unit; all six are required, in any order.
// time_s must rise strictly from row to row. accel_z_g, anglvel_z_dps and temp_c
// may be empty — then in every row: a 2-axis part (ADXC1500) leaves accel_z empty,
// a plain accelerometer the gyro and temperature. Numbers are C-locale decimals
// (std::from_chars), finite. The writer prints time with 9 decimals (the sample's
// nanoseconds exactly) and the rest in the shortest form that reads back exactly.
//
// Errors are tilt::csv_error: "<file>:<line>: column <n> (<name>): <what>".
#pragma once

#include <array>
#include <filesystem>
#include <fstream>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tilt/atomic_file.hpp"
#include "tilt/sample.hpp"

namespace tilt {

inline constexpr const char *capture_header =
	"time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c";

struct capture_metadata {
	std::string model;    // "adxc1500", "adxc1501"; empty when not given
	std::string serial;
	std::string position; // calibration position, e.g. "+x", "-x", "flat"
	double rate_hz = 0.0; // 0 when not given
	// Any other "key=value" comments, in file order.
	std::vector<std::pair<std::string, std::string>> extra;
};

class capture_writer {
public:
	// accel_axes 2 leaves accel_z empty; has_gyro / has_temperature false leave
	// those columns empty. Throws csv_error when the file cannot be created.
	capture_writer(const std::filesystem::path &path, const capture_metadata &meta,
		       unsigned accel_axes = 3, bool has_gyro = true, bool has_temperature = true);
	capture_writer(std::ostream &out, const capture_metadata &meta, unsigned accel_axes = 3,
		       bool has_gyro = true, bool has_temperature = true);

	void write(const sample &s);
	// Flush and report a write error (disk full ...) as csv_error. A file
	// appears (or replaces the old one) only here: a writer destroyed without
	// close() leaves nothing behind.
	void close();

private:
	void start(const capture_metadata &meta);

	std::unique_ptr<atomic_file> file_; // a path: written atomically, in place at close()
	std::ostream *out_;
	std::string name_;
	unsigned accel_axes_;
	bool has_gyro_;
	bool has_temperature_;
};

class capture_reader {
public:
	// Reads the comments and the header now; throws csv_error.
	explicit capture_reader(const std::filesystem::path &path);
	capture_reader(std::istream &in, std::string name);

	[[nodiscard]] const capture_metadata &metadata() const { return meta_; }
	// Known once the first row was read by next(); before that 3 and true.
	[[nodiscard]] unsigned accel_axes() const { return accel_axes_; }
	[[nodiscard]] bool has_gyro() const { return has_gyro_; }
	[[nodiscard]] bool has_temperature() const { return has_temperature_; }
	[[nodiscard]] const std::string &name() const { return name_; }

	// The next sample; false at the end of the file. Throws csv_error naming the
	// line and column of a bad row. No allocation per row once warmed up.
	bool next(sample &s);

private:
	enum column : std::size_t { c_time, c_ax, c_ay, c_az, c_gyro, c_temp, column_count };

	void read_header();
	bool read_row(sample &s);
	[[noreturn]] void fail(std::size_t col, const std::string &what) const;

	std::ifstream file_;
	std::istream *in_;
	std::string name_;
	capture_metadata meta_;
	std::array<std::size_t, column_count> field_of_{}; // column → field index in a row
	std::string line_;
	std::size_t line_no_ = 0;
	std::size_t rows_ = 0;
	std::int64_t last_time_ns_ = 0;
	unsigned accel_axes_ = 3;
	bool has_gyro_ = true;
	bool has_temperature_ = true;
};

// Every sample of a file (tests, small captures).
[[nodiscard]] std::vector<sample> read_capture(const std::filesystem::path &path,
					       capture_metadata *meta = nullptr);

} // namespace tilt
