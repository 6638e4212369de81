// SPDX-License-Identifier: MIT
#include "tilt/inclination.hpp"

#include <cmath>

namespace tilt {

angle_result single_axis_inclination(g_force a)
{
	const double v = a.value();
	if (std::isnan(v))
		return {degrees(v), true};
	if (v >= 1.0)
		return {degrees(90.0), true};
	if (v <= -1.0)
		return {degrees(-90.0), true};
	return {to_deg(radians(std::asin(v))), false};
}

degrees dual_axis_inclination(g_force along, g_force across)
{
	return to_deg(radians(std::atan2(along.value(), across.value())));
}

attitude tri_axis_attitude(const std::array<g_force, 3> &a)
{
	const double x = a[0].value();
	const double y = a[1].value();
	const double z = a[2].value();
	attitude r;
	// Below 1 mg the direction of gravity is unknown: the part is falling or the
	// reading is broken; atan2(0, 0) would return a confident 0°.
	if (x * x + y * y + z * z < 1e-6) {
		r.saturated = true;
		return r;
	}
	r.pitch = to_deg(radians(std::atan2(x, std::sqrt(y * y + z * z))));
	r.roll = to_deg(radians(std::atan2(y, z)));
	return r;
}

g_force reconstruct_z(g_force x, g_force y)
{
	const double q = 1.0 - x.value() * x.value() - y.value() * y.value();
	return g_force(q > 0.0 ? std::sqrt(q) : 0.0);
}

attitude two_axis_attitude(g_force x, g_force y)
{
	const double q = x.value() * x.value() + y.value() * y.value();
	attitude r = tri_axis_attitude({x, y, reconstruct_z(x, y)});
	r.saturated = r.saturated || q >= 1.0;
	return r;
}

} // namespace tilt
