// SPDX-License-Identifier: MIT
// Typed exceptions thrown at libtilt's edges (files, devices, bad arguments).
// Every message names what was wrong and, where it helps, what to do.
#pragma once

#include <stdexcept>
#include <string>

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

// A sample source failed: cannot open, configure or read the sensor.
class backend_error : public error {
public:
	using error::error;
};

} // namespace tilt
