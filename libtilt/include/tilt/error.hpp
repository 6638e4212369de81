// SPDX-License-Identifier: MIT
// Typed exceptions thrown at libtilt's edges (files, devices, bad arguments).
// Every message names what was wrong and, where it helps, what to do.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace tilt {

class error : public std::runtime_error {
public:
	using std::runtime_error::runtime_error;
};

// A calibration cannot be computed from the captures given (too few, inconsistent).
class calibration_error : public error {
public:
	using error::error;
};

// A calibration file is missing, truncated, corrupt, of another version or part.
class store_error : public error {
public:
	using error::error;
};

// A capture file (CSV) is malformed.
class csv_error : public error {
public:
	using error::error;
};

// A file cannot be read or written: missing, not a regular file, too large, or a
// system call failed. path() and reason() let a caller say it in its own words;
// code() is the errno behind it, 0 when there is none (a FIFO, a size limit).
class file_error : public error {
public:
	file_error(const std::string &message, std::string path, std::string reason, int code)
		: error(message), path_(std::move(path)), reason_(std::move(reason)), code_(code)
	{
	}
	[[nodiscard]] const std::string &path() const { return path_; }
	[[nodiscard]] const std::string &reason() const { return reason_; }
	[[nodiscard]] int code() const { return code_; }

private:
	std::string path_;
	std::string reason_;
	int code_;
};

// The file was renamed into place (readers see the new contents) but syncing
// its directory failed: the replacement may not survive a power loss. A caller
// that applies what it wrote applies it, since that is what is on disk now.
class not_durable_error : public file_error {
public:
	using file_error::file_error;
};

// A sample source failed: cannot open, configure or read the sensor.
class backend_error : public error {
public:
	using error::error;
};

} // namespace tilt
