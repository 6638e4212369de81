// SPDX-License-Identifier: MIT
// Samples from any IIO accelerometer or IMU through libiio (local:, ip:HOST, usb:).
// The ADXC150x driver is the target, but adis16475, bmi160, st_lsm6dsx and the like
// expose the same ABI (accel x/y[/z], anglvel_z, temp, timestamp) and work too.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "tilt/backend.hpp"
#include "tilt/calibration.hpp"
#include "tilt/units.hpp"

namespace tilt {

struct iio_options {
	std::string uri = "local:";
	// Device name ("adxc1501"), label, or id ("iio:device0"); empty: the first
	// device with buffered accel x/y channels.
	std::string device;
	// Written to sampling_frequency when > 0; otherwise the device's rate is kept.
	double sample_rate_hz = 0.0;
	// Samples per buffer refill (the poll watermark); 0: about 20 wakeups per second.
	std::size_t batch = 0;
};

// Where each role sits in a device's channel list (-1: absent).
struct iio_channel_map {
	std::array<int, 3> accel{-1, -1, -1};
	int anglvel_z = -1;
	int temp = -1;
	int timestamp = -1;

	[[nodiscard]] unsigned accel_axes() const;
	// accel x and y are required; everything else is optional.
	[[nodiscard]] bool usable() const { return accel[0] >= 0 && accel[1] >= 0; }
};

// What matching needs to know of one channel.
struct iio_channel_desc {
	std::string id; // "accel_x", "anglvel_z", "temp", "timestamp"
	bool input = true;
	bool scan_element = true;
};

// Map channel ids to roles; output and non-buffered channels are ignored.
[[nodiscard]] iio_channel_map match_iio_channels(const std::vector<iio_channel_desc> &channels);

// Does a device (name, label, id) answer to the user's selector?
[[nodiscard]] bool iio_device_matches(std::string_view selector, std::string_view name,
				      std::string_view label, std::string_view id);

// A device's mount matrix attribute ("a, b, c; d, e, f; g, h, i", see mount.hpp):
// identity when the device has none (empty text); throws backend_error naming the
// attribute when the driver's text is malformed or not a rotation.
[[nodiscard]] matrix3 iio_mount_matrix(std::string_view attribute_text);

// raw → physical, as the IIO ABI defines it: (raw + offset) · scale.
struct iio_scaling {
	double scale = 1.0;
	double offset = 0.0;
	[[nodiscard]] constexpr double apply(double raw) const { return (raw + offset) * scale; }
};
// accel in m/s², anglvel in rad/s, temp in m°C.
[[nodiscard]] constexpr g_force iio_accel_to_g(double raw, iio_scaling s)
{
	return g_force(s.apply(raw) / standard_gravity);
}
[[nodiscard]] constexpr deg_per_s iio_anglvel_to_dps(double raw, iio_scaling s)
{
	return deg_per_s(s.apply(raw) * 180.0 / std::numbers::pi);
}
[[nodiscard]] constexpr celsius iio_temp_to_celsius(double raw, iio_scaling s)
{
	return celsius(s.apply(raw) / 1000.0);
}

class iio_backend final : public backend {
public:
	// Opens the context and the device and starts buffered capture.
	// Throws backend_error naming the URI or device and what to check.
	explicit iio_backend(iio_options options);
	~iio_backend() override;

	[[nodiscard]] const sensor_info &info() const override;
	// Changes after a reconnect(): register the new one.
	[[nodiscard]] int poll_fd() const override;
	// A local buffer's batch at the sample rate (its fd wakes per sample);
	// zero over the network, whose reader thread wakes once per batch.
	[[nodiscard]] std::chrono::microseconds batch_interval() const override;
	read_status read(const sample_sink &sink, std::size_t max_samples) override;
	bool reconnect() override;

	// The device's in_accel_mount_matrix (identity when it has none): the sensor
	// frame to the vehicle frame.
	[[nodiscard]] const matrix3 &mount_matrix() const;
	// Samples delivered since the start, for status and benchmarks.
	[[nodiscard]] std::uint64_t samples_read() const;

private:
	struct impl;
	std::unique_ptr<impl> impl_;
};

} // namespace tilt
