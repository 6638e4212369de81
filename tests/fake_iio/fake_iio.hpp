// SPDX-License-Identifier: MIT
// A fake libiio for host tests of the iio backend. It is built as a shared
// library with libiio's soname (libiio.so.0): the test binary links it, so the
// backend's dlopen("libiio.so.0") finds it already loaded and the real backend
// code (device selection, configuration, buffer layout, decoding, the refill
// thread, device loss) runs against it. This header is the tests' side: which
// context exists, what each refill returns, and what the backend did.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <iio.h>

namespace fake_iio {

// The kernel's scan type "le:s12/16>>4" as libiio reports it.
[[nodiscard]] iio_data_format scan_format(bool big_endian, bool is_signed, unsigned bits,
					  unsigned storage, unsigned shift = 0);

struct channel_spec {
	std::string id; // "accel_x", "timestamp", "voltage0"
	iio_data_format format = scan_format(false, true, 16, 16);
	std::map<std::string, std::string> attrs; // "scale" → "0.000598"
	bool output = false;
	bool scan_element = true;
};

struct device_spec {
	std::string id;   // "iio:device0"
	std::string name; // "adxc1501"
	std::string label;
	bool trigger = false;
	std::vector<channel_spec> channels; // in scan index order
	std::map<std::string, std::string> attrs;
};

struct context_spec {
	std::string uri = "fake:";
	std::vector<device_spec> devices;
	// false: like libiio 0.24's network backend, no poll fd and no
	// non-blocking mode (the backend then runs its refill thread).
	bool pollable = true;
};

// What iio_create_context_from_uri(spec.uri) builds from now on; any other URI
// fails with ENOENT. Also clears the refill queue and the counters.
void install(const context_spec &spec);
// No context can be made any more (ENODEV): the device is gone for good.
void uninstall();

// The next refill returns these bytes (whole samples in the layout below) ...
void queue_refill(const std::vector<unsigned char> &bytes);
// ... or this negative errno.
void queue_refill_error(int negative_errno);
// iio_device_create_buffer fails with this errno (0: it works).
void fail_create_buffer(int err);

// The layout of one sample of the open buffer, as the kernel lays it out: the
// enabled channels in scan order, each aligned to its storage size.
[[nodiscard]] std::size_t offset_of(const std::string &channel_id);
[[nodiscard]] std::size_t sample_size();

struct counters {
	int contexts_alive = 0;
	int buffers_alive = 0;
	int refills = 0; // iio_buffer_refill calls that returned
	int cancels = 0;
	bool blocking = true;         // the open buffer's mode
	std::size_t buffer_samples = 0; // samples_count of the open buffer
	std::string trigger;            // name of the trigger set on a device
	std::vector<std::string> enabled; // channel ids enabled on the selected device
	bool waiting = false;             // a blocking refill waits for data now
};
[[nodiscard]] counters stats();
// A device attribute as the backend left it ("sampling_frequency").
[[nodiscard]] std::string device_attr(const std::string &device_id, const std::string &attr);

} // namespace fake_iio
