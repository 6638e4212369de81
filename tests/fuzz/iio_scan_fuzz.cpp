// SPDX-License-Identifier: MIT
// The IIO scan decoder (the iio backend's read path): the first bytes choose a
// scan type — storage 8/16/32/64 bits or any other, real bits, shift, sign,
// endianness, repeat — as a driver's type attribute could; check_scan_type()
// refuses with backend_error or the rest of the bytes are a buffer of elements,
// each decoded and compared with a bit-by-bit reference written here from what
// the type says: bytes in its endianness, >> shift, the low real_bits,
// sign-extended when signed.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "tilt/error.hpp"
#include "tilt/iio_scan.hpp"

namespace {

// Bit i of the element's integer (little-endian bit numbering of the stored value).
unsigned bit_of(const std::uint8_t *e, unsigned bytes, bool big_endian, unsigned i)
{
	const unsigned byte = i / 8; // 0 = least significant
	const std::uint8_t b = e[big_endian ? bytes - 1 - byte : byte];
	return (b >> (i % 8)) & 1u;
}

std::int64_t reference(const tilt::iio_scan_type &t, const std::uint8_t *e)
{
	const unsigned bytes = t.storage_bits / 8;
	// Two's complement in an unsigned accumulator: bits set one by one.
	std::uint64_t v = 0;
	for (unsigned i = 0; i < t.real_bits; ++i)
		v |= std::uint64_t{bit_of(e, bytes, t.big_endian, t.shift + i)} << i;
	const bool negative = t.is_signed && bit_of(e, bytes, t.big_endian, t.shift + t.real_bits - 1);
	for (unsigned i = t.real_bits; negative && i < 64; ++i)
		v |= std::uint64_t{1} << i;
	return static_cast<std::int64_t>(v);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	if (size < 4)
		return 0;
	static constexpr unsigned storages[] = {8, 16, 32, 64};
	tilt::iio_scan_type t;
	// byte 0: bits 0-1 the storage, bit 2 "any storage" (then byte 1 is it),
	// bit 3 signed, bit 4 big-endian, bit 5 repeat 2.
	t.storage_bits = (data[0] & 4) ? data[1] : storages[data[0] & 3];
	t.is_signed = (data[0] & 8) != 0;
	t.big_endian = (data[0] & 16) != 0;
	t.repeat = (data[0] & 32) ? 2 : 1;
	t.real_bits = data[2];
	t.shift = data[3];
	data += 4;
	size -= 4;

	try {
		tilt::check_scan_type(t, "in_accel_x");
	} catch (const tilt::backend_error &e) {
		FUZZ_CHECK_MESSAGE(e.what());
		return 0;
	}
	FUZZ_CHECK(t.storage_bits == 8 || t.storage_bits == 16 || t.storage_bits == 32 ||
		   t.storage_bits == 64);
	FUZZ_CHECK(t.real_bits >= 1 && t.shift + t.real_bits <= t.storage_bits && t.repeat == 1);

	const unsigned bytes = t.storage_bits / 8;
	for (std::size_t off = 0; off + bytes <= size; off += bytes) {
		const std::int64_t got = tilt::decode_scan_element(t, data + off);
		FUZZ_CHECK(got == reference(t, data + off));
		if (t.real_bits <= 62) {
			const std::int64_t span = std::int64_t{1} << (t.real_bits - (t.is_signed ? 1 : 0));
			FUZZ_CHECK(t.is_signed ? (got >= -span && got < span) : (got >= 0 && got < span));
		}
	}
	return 0;
}
