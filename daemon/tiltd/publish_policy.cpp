// SPDX-License-Identifier: MIT
#include "publish_policy.hpp"

#include <cmath>

namespace tiltd {

std::vector<const char *> property_names(std::uint32_t mask)
{
	static constexpr struct {
		property p;
		const char *name;
	} names[] = {
		{prop_pitch, "Pitch"},
		{prop_roll, "Roll"},
		{prop_accuracy, "Accuracy"},
		{prop_temperature, "Temperature"},
		{prop_yaw_rate, "YawRate"},
		{prop_stationary, "Stationary"},
		{prop_calibration_state, "CalibrationState"},
		{prop_sample_rate, "SampleRate"},
		{prop_averaging, "Averaging"},
		{prop_sensor_state, "SensorState"},
		{prop_timestamp, "Timestamp"},
		{prop_sensor, "Sensor"},
		{prop_captures, "Captures"},
		{prop_capturing, "Capturing"},
		{prop_pending, "Pending"},
	};
	std::vector<const char *> out;
	for (const auto &n : names)
		if (mask & n.p)
			out.push_back(n.name);
	return out;
}

namespace {
// NaN (no reading) to a number and back is a change; NaN to NaN is not.
bool moved(double published, double now, double band)
{
	const bool pn = std::isnan(published), nn = std::isnan(now);
	if (pn || nn)
		return pn != nn;
	return std::fabs(now - published) > band;
}
} // namespace

std::uint32_t publish_policy::update(const reading_values &now)
{
	std::uint32_t mask = 0;
	auto check = [&](double reading_values::*f, double band, property p) {
		if (moved(published_.*f, now.*f, band)) {
			published_.*f = now.*f;
			mask |= p;
		}
	};
	check(&reading_values::pitch, bands_.angle, prop_pitch);
	check(&reading_values::roll, bands_.angle, prop_roll);
	check(&reading_values::accuracy, bands_.angle, prop_accuracy);
	check(&reading_values::temperature, bands_.temperature, prop_temperature);
	check(&reading_values::yaw_rate, bands_.yaw_rate, prop_yaw_rate);
	if (now.stationary != published_.stationary) {
		published_.stationary = now.stationary;
		mask |= prop_stationary;
	}
	if (now.averaging != published_.averaging) {
		published_.averaging = now.averaging;
		mask |= prop_averaging;
	}
	if (mask != 0 && now.timestamp != published_.timestamp) {
		published_.timestamp = now.timestamp;
		mask |= prop_timestamp;
	}
	return mask;
}

} // namespace tiltd
