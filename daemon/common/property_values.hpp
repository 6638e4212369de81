// SPDX-License-Identifier: MIT
// The values of tiltd's properties, one slot per row of tilt1::properties: what
// the getters, GetSnapshot and PropertiesChanged put on the wire and what the
// publish policy compares.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "tilt1_api.hpp"

struct sd_bus_message;

namespace tiltd {

using tilt1::property;

// One entry of Captures, a(sudd): position, samples, temperature (°C), noise (mg).
struct capture_row {
	std::string position;
	std::uint32_t samples = 0;
	double temperature = 0.0;
	double noise_mg = 0.0;
	friend bool operator==(const capture_row &, const capture_row &) = default;
};

using property_value = std::variant<double, bool, std::uint32_t, std::uint64_t, std::string,
				    std::vector<double>, std::vector<capture_row>>;

class property_values {
public:
	// Every property at "no reading": NaN, false, 0, "" or empty, by its signature.
	property_values();

	[[nodiscard]] const property_value &operator[](property p) const { return v_[tilt1::index(p)]; }
	[[nodiscard]] property_value &operator[](property p) { return v_[tilt1::index(p)]; }

private:
	std::array<property_value, tilt1::property_count> v_;
};

inline constexpr double no_reading = std::numeric_limits<double>::quiet_NaN();

// The D-Bus signature of the value a slot holds.
[[nodiscard]] const char *signature_of(const property_value &v);

// The value itself (a getter's reply), or a{sv}'s entry {name: value}.
int append_value(sd_bus_message *m, const property_value &v);
int append_entry(sd_bus_message *m, const char *name, const property_value &v);

// a{sv} of the properties in `mask` (property bits), in table order.
int append_dict(sd_bus_message *m, const property_values &values, std::uint32_t mask);

} // namespace tiltd
