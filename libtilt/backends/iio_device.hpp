// SPDX-License-Identifier: MIT
// The device side of the IIO backend: finding the device in a context, what its
// channels are and how to decode them (lanes), and the attributes configure()
// reads or writes: mount matrix, trigger, sampling frequency, identity.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "iio_library.hpp"
#include "tilt/backend.hpp"
#include "tilt/iio_backend.hpp"
#include "tilt/iio_scan.hpp"

namespace tilt::iio_detail {

struct context_deleter {
	void operator()(iio_context *c) const { iio().iio_context_destroy(c); }
};
struct buffer_deleter {
	void operator()(iio_buffer *b) const { iio().iio_buffer_destroy(b); }
};
using context_ptr = std::unique_ptr<iio_context, context_deleter>;
using buffer_ptr = std::unique_ptr<iio_buffer, buffer_deleter>;

// What messages and sensor_info call the device ("" for what it lacks).
struct device_names {
	std::string name;  // the driver's name: "adxc1501"
	std::string id;    // "iio:device0"
	std::string label; // from the device tree, often empty
	[[nodiscard]] const std::string &shown() const { return name.empty() ? id : name; }
};
[[nodiscard]] device_names names_of(const iio_device *dev);

// The device the options select: by name, label or id, or else the first one with
// buffered accel x/y channels. nullptr when there is none.
[[nodiscard]] iio_device *find_device(iio_context *ctx, const std::string &selector);

// One scan element: where it sits in a sample, how to decode and scale it.
struct lane {
	iio_channel *chn = nullptr;
	iio_scan_type type;
	iio_scaling scaling;
	std::ptrdiff_t offset = 0; // bytes from the start of a sample

	[[nodiscard]] bool present() const { return chn != nullptr; }
	[[nodiscard]] std::int64_t decode(const char *sample_start) const noexcept
	{
		return decode_scan_element(type, sample_start + offset);
	}
};

struct lanes {
	std::array<lane, 3> accel{};
	lane anglvel;
	lane temp;
	lane timestamp;
	unsigned accel_axes = 0;

	template <class F>
	void each(F f)
	{
		for (auto &l : accel)
			f(l);
		f(anglvel);
		f(temp);
		f(timestamp);
	}
	// Where each lane sits in the samples of a filled buffer.
	void place(iio_buffer *buf);
	// The sample that starts at `p`.
	[[nodiscard]] sample decode(const char *p) const;
};

// Enables the channels of each role (and only those), with their scan types and
// scale/offset. Throws backend_error for a device without buffered accel x/y or
// a scan type the decoder does not handle.
[[nodiscard]] lanes bind_lanes(iio_device *dev, const device_names &names);

// in_accel_mount_matrix, wherever the driver put it; identity when absent.
[[nodiscard]] matrix3 read_mount_matrix(const iio_device *dev, const iio_channel *accel_x);

// The device's own trigger (<name>-dev<N>) when it has one; otherwise the trigger
// already set (e.g. an hrtimer set up by the integrator) is kept.
void select_own_trigger(iio_context *ctx, iio_device *dev, const device_names &names);

// Writes sampling_frequency when rate_hz > 0; returns the device's rate (0 when
// unknown).
[[nodiscard]] double apply_sample_rate(iio_device *dev, const device_names &names, double rate_hz);

[[nodiscard]] sensor_info describe_sensor(const iio_device *dev, const device_names &names,
					  const std::string &uri, const lanes &l, double rate_hz);

// Samples per refill: the option, or about 20 wakeups per second.
[[nodiscard]] std::size_t batch_size(std::size_t option, double rate_hz);
// The time `batch` samples take at `rate_hz`; zero for an unknown rate.
[[nodiscard]] std::chrono::microseconds batch_duration(std::size_t batch, double rate_hz);

// A refill error that means the device is gone (unbind, unplug, iiod lost).
[[nodiscard]] bool lost_device_error(ssize_t err);

} // namespace tilt::iio_detail
