// SPDX-License-Identifier: MIT
#include "tilt/flip.hpp"

#include <string>

#include "tilt/error.hpp"

namespace tilt {

offset_gain flip_fit(g_force plus_1g, g_force minus_1g)
{
	const double p = plus_1g.value();
	const double m = minus_1g.value();
	// A real part reads about +1 g and −1 g; anything with the order reversed or
	// no spread means the orientations were mixed up or the axis is dead, and a
	// gain ≤ 0 would silently invert or blow up every later reading.
	if (!(p - m > 0.2))
		throw calibration_error("flip calibration: the +1 g capture (" + std::to_string(p) +
					" g) must read clearly above the -1 g capture (" +
					std::to_string(m) + " g); check the orientations");
	return {g_force((p + m) / 2.0), (p - m) / 2.0};
}

g_force mean_of(std::span<const g_force> values)
{
	if (values.empty())
		throw calibration_error("cannot average an empty capture");
	double s = 0.0;
	for (auto v : values)
		s += v.value();
	return g_force(s / static_cast<double>(values.size()));
}

std::array<g_force, 3> zero_g_offsets(const std::array<g_force, 3> &level_mean, axis up,
				      unsigned axes)
{
	std::array<g_force, 3> off{};
	for (unsigned i = 0; i < axes && i < 3; ++i)
		off[i] = i == up ? level_mean[i] - g_force(1.0) : level_mean[i];
	return off;
}

} // namespace tilt
