// SPDX-License-Identifier: MIT
// Which org.tiltd.Tilt1 properties to announce: a value is republished only when it
// moved by more than its deadband since it was last published, a state is
// republished when it changes. Pure, so the policy is tested without a bus.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace tiltd {

// One bit per property of org.tiltd.Tilt1 (and two of .Calibration).
enum property : std::uint32_t {
	prop_pitch = 1u << 0,
	prop_roll = 1u << 1,
	prop_accuracy = 1u << 2,
	prop_temperature = 1u << 3,
	prop_yaw_rate = 1u << 4,
	prop_stationary = 1u << 5,
	prop_calibration_state = 1u << 6,
	prop_sample_rate = 1u << 7,
	prop_averaging = 1u << 8,
	prop_sensor_state = 1u << 9,
	prop_timestamp = 1u << 10,
	prop_sensor = 1u << 11,
	// org.tiltd.Tilt1.Calibration
	prop_captures = 1u << 16,
	prop_capturing = 1u << 17,
	prop_pending = 1u << 18,
};
inline constexpr std::uint32_t main_interface_props = 0xffffu;
inline constexpr std::uint32_t calibration_interface_props = 0xffff0000u;

// The D-Bus names of the properties set in `mask`, in a fixed order.
[[nodiscard]] std::vector<const char *> property_names(std::uint32_t mask);

inline constexpr double no_reading = std::numeric_limits<double>::quiet_NaN();

// The values of the reading properties, as published or as they are now.
struct reading_values {
	double pitch = no_reading;
	double roll = no_reading;
	double accuracy = no_reading;
	double temperature = no_reading;
	double yaw_rate = no_reading;
	bool stationary = false;
	std::uint32_t averaging = 0;
	std::uint64_t timestamp = 0; // µs
};

struct deadbands {
	double angle = 0.01;       // ° for Pitch, Roll and Accuracy
	double temperature = 0.05; // °C
	double yaw_rate = 0.05;    // °/s
};

class publish_policy {
public:
	explicit publish_policy(deadbands d = {}) : bands_(d) {}
	void set_deadbands(deadbands d) { bands_ = d; }

	// Compare `now` with what was last published; take over and report (as
	// property bits) what moved beyond its deadband. Timestamp goes out with any
	// other reading property, never alone: time always moves.
	std::uint32_t update(const reading_values &now);

	// Forget what was published (new sensor, reconnect): the next update
	// republishes everything that has a value.
	void reset() { published_ = {}; }

	[[nodiscard]] const reading_values &published() const { return published_; }

private:
	deadbands bands_;
	reading_values published_;
};

} // namespace tiltd
