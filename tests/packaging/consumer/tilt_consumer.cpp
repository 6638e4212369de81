// SPDX-License-Identifier: MIT
// A program of someone else's, built against the installed libtilt-dev: the
// attitude of a known gravity vector against its known angles, and a
// calibration through the store's JSON text and back (nlohmann_json, and the
// CRC-32 from zlib that libtilt's link interface pulls in) keeping its part.
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <tilt/calibration.hpp>
#include <tilt/inclination.hpp>
#include <tilt/store.hpp>

int main()
{
	constexpr double pitch = 10.0;
	constexpr double roll = 20.0;
	const double p = pitch * std::numbers::pi / 180.0;
	const double r = roll * std::numbers::pi / 180.0;
	const std::array<tilt::g_force, 3> a{tilt::g_force(std::sin(p)),
					     tilt::g_force(std::cos(p) * std::sin(r)),
					     tilt::g_force(std::cos(p) * std::cos(r))};
	const tilt::attitude att = tilt::tri_axis_attitude(a);
	const bool angles_ok = std::fabs(att.pitch.value() - pitch) < 1e-9 &&
			       std::fabs(att.roll.value() - roll) < 1e-9 && !att.saturated;
	std::printf("pitch %.6f roll %.6f\n", att.pitch.value(), att.roll.value());

	tilt::calibration cal;
	cal.model = "adxc1501";
	cal.serial = "SN-42";
	const std::string text = tilt::to_json_text(cal);
	const tilt::calibration back = tilt::from_json_text(text);
	const bool store_ok = back.model == "adxc1501" && back.serial == "SN-42" &&
			      text.find("crc32") != std::string::npos;
	std::printf("store round trip: model %s serial %s\n", back.model.c_str(), back.serial.c_str());
	return angles_ok && store_ok ? 0 : 1;
}
