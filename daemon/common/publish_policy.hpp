// SPDX-License-Identifier: MIT
// Which org.tiltd.Tilt1 properties to announce, by each property's publish_rule
// in tilt1::properties: a reading is republished only when it moved by more than
// its deadband since it was last published, a reading's state when it changes,
// Timestamp and SamplesDropped only with any other of them. Pure, so the policy is tested without a bus.
#pragma once

#include <cstdint>

#include "property_values.hpp"

namespace tiltd {

struct deadbands {
	double angle = 0.01;       // ° for Pitch, Roll and Accuracy
	double temperature = 0.05; // °C
	double yaw_rate = 0.05;    // °/s
};

// The properties whose value comes from the reading (every rule but state).
[[nodiscard]] std::uint32_t reading_properties();

class publish_policy {
public:
	explicit publish_policy(deadbands d = {}) : bands_(d) {}
	void set_deadbands(deadbands d) { bands_ = d; }

	// Compare the reading properties of `now` with what was last published;
	// take over and report (as property bits) what moved beyond its deadband.
	// Properties of rule state are not looked at.
	std::uint32_t update(const property_values &now);

	// Forget what was published (new sensor, reconnect): the next update
	// republishes everything that has a value.
	void reset() { published_ = {}; }

	[[nodiscard]] const property_values &published() const { return published_; }

private:
	deadbands bands_;
	property_values published_;
};

} // namespace tiltd
