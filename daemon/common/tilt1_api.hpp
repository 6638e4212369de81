// SPDX-License-Identifier: MIT
// The D-Bus API of tiltd, org.tiltd.Tilt1 (daemon/org.tiltd.Tilt1.xml), defined
// once for the daemon and its client: the names, the named errors and the table
// of properties. tiltd builds its vtables, getters, GetSnapshot, PropertiesChanged
// and publish policy from the table; tiltctl lists and orders properties by it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace tilt1 {

inline constexpr const char *bus_name = "org.tiltd.Tilt1";
inline constexpr const char *object_path = "/org/tiltd/Tilt1";
inline constexpr const char *main_interface = "org.tiltd.Tilt1";
inline constexpr const char *calibration_interface = "org.tiltd.Tilt1.Calibration";

namespace error {
inline constexpr const char *invalid_argument = "org.tiltd.Error.InvalidArgument";
inline constexpr const char *busy = "org.tiltd.Error.Busy";
inline constexpr const char *no_sensor = "org.tiltd.Error.NoSensor";
inline constexpr const char *not_stationary = "org.tiltd.Error.NotStationary";
inline constexpr const char *cancelled = "org.tiltd.Error.Cancelled";
inline constexpr const char *not_enough_captures = "org.tiltd.Error.NotEnoughCaptures";
// A capture whose mean does not match its position within the part's specified
// errors (the part was held otherwise): refused at Capture, named at Compute.
inline constexpr const char *implausible_capture = "org.tiltd.Error.ImplausibleCapture";
// Measure: the bound was not reached in time; the bound is below what the part
// can reach at all (the message says what it can).
inline constexpr const char *measure_timed_out = "org.tiltd.Error.MeasureTimedOut";
inline constexpr const char *accuracy_unreachable = "org.tiltd.Error.AccuracyUnreachable";
inline constexpr const char *invalid_calibration = "org.tiltd.Error.InvalidCalibration";
inline constexpr const char *nothing_pending = "org.tiltd.Error.NothingPending";
inline constexpr const char *store_failed = "org.tiltd.Error.StoreFailed";
inline constexpr const char *access_denied = "org.tiltd.Error.AccessDenied";
} // namespace error

// The values of SensorState.
namespace sensor_state {
inline constexpr const char *running = "running";
inline constexpr const char *no_sensor = "no-sensor";
inline constexpr const char *fault = "fault";
} // namespace sensor_state

// The properties, in the documented order (the XML's, GetSnapshot's, tiltctl's).
enum class property : unsigned {
	pitch,
	roll,
	accuracy,
	temperature,
	yaw_rate,
	stationary,
	calibration_state,
	sample_rate,
	averaging,
	sensor_state,
	timestamp,
	sensor,
	samples_dropped,
	captures,
	capturing,
	pending,
	offset_tracking,
	offset_correction,
	offset_uncertainty,
	offset_periods,
	offset_periods_seen,
};
inline constexpr std::size_t property_count = 21;

// When tiltd announces a property (PropertiesChanged) and what its getter answers.
enum class publish_rule {
	angle,       // a reading: republished when it moved beyond the angle deadband
	temperature, // a reading, with the temperature deadband
	yaw_rate,    // a reading, with the yaw-rate deadband
	on_change,   // a reading's state (Stationary, Averaging): on every change
	// Timestamp, SamplesDropped: with any other reading property, never alone
	// (a counter that moves while the part is parked wakes no subscriber)
	with_reading,
	state,       // not from the reading: announced when it changes, read live
};

struct property_info {
	property id;
	const char *name;
	const char *interface;
	const char *signature;
	publish_rule rule;
};

inline constexpr std::array<property_info, property_count> properties{{
	{property::pitch, "Pitch", main_interface, "d", publish_rule::angle},
	{property::roll, "Roll", main_interface, "d", publish_rule::angle},
	{property::accuracy, "Accuracy", main_interface, "d", publish_rule::angle},
	{property::temperature, "Temperature", main_interface, "d", publish_rule::temperature},
	{property::yaw_rate, "YawRate", main_interface, "d", publish_rule::yaw_rate},
	{property::stationary, "Stationary", main_interface, "b", publish_rule::on_change},
	{property::calibration_state, "CalibrationState", main_interface, "s", publish_rule::state},
	{property::sample_rate, "SampleRate", main_interface, "d", publish_rule::state},
	{property::averaging, "Averaging", main_interface, "u", publish_rule::on_change},
	{property::sensor_state, "SensorState", main_interface, "s", publish_rule::state},
	{property::timestamp, "Timestamp", main_interface, "t", publish_rule::with_reading},
	{property::sensor, "Sensor", main_interface, "s", publish_rule::state},
	{property::samples_dropped, "SamplesDropped", main_interface, "t", publish_rule::with_reading},
	{property::captures, "Captures", calibration_interface, "a(sudd)", publish_rule::state},
	{property::capturing, "Capturing", calibration_interface, "b", publish_rule::state},
	{property::pending, "Pending", calibration_interface, "b", publish_rule::state},
	{property::offset_tracking, "OffsetTracking", calibration_interface, "s", publish_rule::state},
	{property::offset_correction, "OffsetCorrection", calibration_interface, "ad", publish_rule::state},
	{property::offset_uncertainty, "OffsetUncertainty", calibration_interface, "ad", publish_rule::state},
	{property::offset_periods, "OffsetPeriods", calibration_interface, "t", publish_rule::state},
	{property::offset_periods_seen, "OffsetPeriodsSeen", calibration_interface, "t", publish_rule::state},
}};

[[nodiscard]] constexpr std::size_t index(property p) { return static_cast<std::size_t>(p); }
[[nodiscard]] constexpr const property_info &info(property p) { return properties[index(p)]; }

// Each entry sits at its enum's index: index(p) finds p's row.
inline constexpr bool table_in_enum_order = [] {
	for (std::size_t i = 0; i < properties.size(); ++i)
		if (index(properties[i].id) != i)
			return false;
	return true;
}();
static_assert(table_in_enum_order, "tilt1::properties must list the properties in enum order");

// A set of properties, one bit each.
[[nodiscard]] constexpr std::uint32_t bit(property p) { return 1u << index(p); }

[[nodiscard]] constexpr std::uint32_t interface_properties(std::string_view interface)
{
	std::uint32_t mask = 0;
	for (const auto &p : properties)
		if (interface == p.interface)
			mask |= bit(p.id);
	return mask;
}

// The row of `name` on `interface`, or nullptr.
[[nodiscard]] constexpr const property_info *find_property(std::string_view interface,
							    std::string_view name)
{
	for (const auto &p : properties)
		if (interface == p.interface && name == p.name)
			return &p;
	return nullptr;
}

} // namespace tilt1
