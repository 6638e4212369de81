// SPDX-License-Identifier: MIT
// One IIO scan element as it sits in a buffer: the kernel's scan type
// ("le:s12/16>>4": endianness, sign, real bits, storage bits, shift). Decoding is
// ours, not libiio's iio_channel_convert, so it is one pure function a host test
// (and a fuzzer) can feed bytes to.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace tilt {

struct iio_scan_type {
	unsigned storage_bits = 16; // bytes taken in the buffer × 8: 8, 16, 32 or 64
	unsigned real_bits = 16;    // bits of value after the shift
	unsigned shift = 0;         // right shift before the value is taken
	bool is_signed = true;
	bool big_endian = false;
	unsigned repeat = 1; // elements per channel per scan; only 1 is used here
};

// "le:s12/16>>4", as the kernel writes a channel's type attribute.
[[nodiscard]] std::string to_string(const iio_scan_type &t);

// Throws backend_error naming the channel when the type is one the decoder does
// not handle (storage other than 8/16/32/64 bits, real bits of 0 or beyond the
// storage after the shift, repeat ≠ 1).
void check_scan_type(const iio_scan_type &t, std::string_view channel);

// The element's value: bytes in the type's endianness, shifted right, masked to
// real_bits and sign-extended when signed. `element` points at storage_bits/8
// bytes; no alignment needed. The type must have passed check_scan_type.
[[nodiscard]] std::int64_t decode_scan_element(const iio_scan_type &t, const void *element) noexcept;

} // namespace tilt
