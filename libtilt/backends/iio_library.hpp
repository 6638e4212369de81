// SPDX-License-Identifier: MIT
// libiio, loaded with dlopen when the first IIO backend is made, not linked: its
// dependency tree (libxml2 and ICU, libusb, avahi, libdbus) costs about 1.4 MB of
// resident memory that runs on the dummy or replay backend never use. iio.h still
// gives the types and, through decltype, each function's exact type.
//
// The seam is the soname: whatever object answers to libiio.so.0 is used. The
// host tests link a fake libiio of that soname (tests/fake_iio/) and so drive
// the real backend code without a device.
#pragma once

#include <iio.h>

namespace tilt::iio_detail {

#define TILT_IIO_FUNCTIONS(X) \
	X(iio_buffer_cancel) \
	X(iio_buffer_destroy) \
	X(iio_buffer_end) \
	X(iio_buffer_first) \
	X(iio_buffer_get_poll_fd) \
	X(iio_buffer_refill) \
	X(iio_buffer_set_blocking_mode) \
	X(iio_buffer_start) \
	X(iio_buffer_step) \
	X(iio_channel_attr_read) \
	X(iio_channel_attr_read_double) \
	X(iio_channel_disable) \
	X(iio_channel_enable) \
	X(iio_channel_find_attr) \
	X(iio_channel_get_data_format) \
	X(iio_channel_get_id) \
	X(iio_channel_is_output) \
	X(iio_channel_is_scan_element) \
	X(iio_context_destroy) \
	X(iio_context_get_device) \
	X(iio_context_get_devices_count) \
	X(iio_create_context_from_uri) \
	X(iio_device_attr_read) \
	X(iio_device_attr_read_double) \
	X(iio_device_attr_write_double) \
	X(iio_device_create_buffer) \
	X(iio_device_find_attr) \
	X(iio_device_get_channel) \
	X(iio_device_get_channels_count) \
	X(iio_device_get_id) \
	X(iio_device_get_label) \
	X(iio_device_get_name) \
	X(iio_device_is_trigger) \
	X(iio_device_set_trigger)

struct iio_api {
#define TILT_IIO_MEMBER(name) decltype(&::name) name = nullptr;
	TILT_IIO_FUNCTIONS(TILT_IIO_MEMBER)
#undef TILT_IIO_MEMBER
};

// The library's functions; loads it on first use (once per process) and throws
// backend_error saying which package to install when it cannot be loaded.
[[nodiscard]] const iio_api &iio();

} // namespace tilt::iio_detail
