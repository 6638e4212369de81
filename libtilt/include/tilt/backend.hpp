// SPDX-License-Identifier: MIT
// Where samples come from. A backend knows devices, files or a simulation, and
// hands over every decoded sample; it knows nothing of angles or calibration.
#pragma once

#include <cstddef>
#include <chrono>
#include <functional>
#include <string>

#include "tilt/calibration.hpp"
#include "tilt/part_identity.hpp"
#include "tilt/sample.hpp"

namespace tilt {

// What the backend found. `model` is the part ("adxc1500", "adxc1501", or the IIO
// device name of another accelerometer); calibrations are bound to model+serial
// by the rule of tilt/part_identity.hpp. Unknown is "" for both.
struct sensor_info {
	std::string model;       // empty when unknown (a capture without '# model=')
	std::string serial;      // empty when the part has none
	std::string description; // human readable: URI, device path, "simulated", file
	unsigned accel_axes = 3;
	bool has_gyro = true;
	bool has_temperature = true;
	double sample_rate_hz = 0.0; // 0 when unknown (e.g. a replay without time)
	// Sensor frame → vehicle frame (the IIO in_accel_mount_matrix, see mount.hpp);
	// identity for a part that does not say.
	matrix3 mount = identity3;
};

[[nodiscard]] inline part_identity identity_of(const sensor_info &info)
{
	return {info.model, info.serial};
}

enum class read_status {
	ok,          // zero or more samples were delivered; more may come
	end_of_data, // a finite source (file, bounded simulation) is exhausted
	device_lost, // the device vanished (unbind, unplug); see backend::reconnect()
};

using sample_sink = std::function<void(const sample &)>;

class backend {
public:
	virtual ~backend() = default;
	backend() = default;
	backend(const backend &) = delete;
	backend &operator=(const backend &) = delete;

	[[nodiscard]] virtual const sensor_info &info() const = 0;

	// A file descriptor to poll for POLLIN inside an event loop, or -1 for a source
	// that is always ready (files, an unpaced simulation).
	[[nodiscard]] virtual int poll_fd() const = 0;

	// A poll_fd() that wakes its poller for every sample although read() takes
	// them a batch at a time (an IIO buffer: the kernel wakes the poll queue on
	// each sample it pushes, whatever the watermark) is cheaper read on a
	// clock: this is the time one batch takes to arrive. Zero: wait on
	// poll_fd().
	[[nodiscard]] virtual std::chrono::microseconds batch_interval() const { return {}; }

	// Deliver the samples that are ready now, at most max_samples of them, without
	// blocking when poll_fd() >= 0. Every sample read is delivered: none is dropped.
	virtual read_status read(const sample_sink &sink, std::size_t max_samples) = 0;

	// After device_lost: try to find and open the device again. Returns true when the
	// backend runs again; the default is a source that cannot come back.
	virtual bool reconnect() { return false; }
};

} // namespace tilt
