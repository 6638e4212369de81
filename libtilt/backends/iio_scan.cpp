// SPDX-License-Identifier: MIT
#include "tilt/iio_scan.hpp"

#include "tilt/error.hpp"

namespace tilt {

std::string to_string(const iio_scan_type &t)
{
	std::string s = t.big_endian ? "be:" : "le:";
	s += t.is_signed ? 's' : 'u';
	s += std::to_string(t.real_bits) + "/" + std::to_string(t.storage_bits);
	if (t.repeat > 1)
		s += "X" + std::to_string(t.repeat);
	s += ">>" + std::to_string(t.shift);
	return s;
}

void check_scan_type(const iio_scan_type &t, std::string_view channel)
{
	const auto refuse = [&](const std::string &why) {
		return backend_error("IIO channel " + std::string(channel) + " has scan type " +
				     to_string(t) + ": " + why);
	};
	if (t.storage_bits != 8 && t.storage_bits != 16 && t.storage_bits != 32 && t.storage_bits != 64)
		throw refuse("unsupported " + std::to_string(t.storage_bits) +
			     "-bit storage (8, 16, 32 or 64)");
	if (t.real_bits == 0 || t.shift >= t.storage_bits || t.real_bits > t.storage_bits - t.shift)
		throw refuse("the value does not fit its storage");
	if (t.repeat != 1)
		throw refuse("repeated elements are not supported");
}

std::int64_t decode_scan_element(const iio_scan_type &t, const void *element) noexcept
{
	const auto *b = static_cast<const unsigned char *>(element);
	const unsigned n = t.storage_bits / 8;
	std::uint64_t raw = 0;
	for (unsigned k = 0; k < n; ++k)
		raw = (raw << 8) | b[t.big_endian ? k : n - 1 - k];
	raw >>= t.shift;
	if (t.real_bits < 64) {
		const std::uint64_t mask = (std::uint64_t{1} << t.real_bits) - 1;
		raw &= mask;
		if (t.is_signed && (raw >> (t.real_bits - 1)) != 0)
			raw |= ~mask;
	}
	return static_cast<std::int64_t>(raw);
}

} // namespace tilt
