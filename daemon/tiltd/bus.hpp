// SPDX-License-Identifier: MIT
// The sd-bus vtables of /org/tiltd/Tilt1 (org.tiltd.Tilt1 in bus.cpp,
// org.tiltd.Tilt1.Calibration in calibration_bus.cpp) and their marshalling.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bus_guard.hpp"
#include "sd_handles.hpp"
#include "tilt/capture.hpp"

namespace tiltd {

class manager;

// Registers both interfaces on the manager's bus; the slots keep them alive.
void add_bus_objects(manager &m, std::vector<slot_ptr> &slots);
void add_calibration_object(manager &m, std::vector<slot_ptr> &slots);

// PropertiesChanged of org.tiltd.Tilt1 for the properties in `props` (property
// bits), with the values the getters give. The same signal as
// sd_bus_emit_properties_changed_strv() at a fraction of its cost: that one
// looks every property up in the object tree and calls its getter, and the
// reading goes out 10 times a second.
int emit_main_properties_changed(const manager &m, std::uint32_t props);

// Capture's reply body: a{sv} Position, Samples, Temperature, AccelX/Y/Z, NoiseRms.
int build_capture_result(sd_bus_message *m, const std::string &position,
			 const tilt::capture_result &r, double noise_mg);

// a{sv} helpers.
int append_dict_double(sd_bus_message *m, const char *key, double v);
int append_dict_uint(sd_bus_message *m, const char *key, std::uint32_t v);
int append_dict_uint64(sd_bus_message *m, const char *key, std::uint64_t v);
int append_dict_bool(sd_bus_message *m, const char *key, bool v);
int append_dict_string(sd_bus_message *m, const char *key, const std::string &v);

} // namespace tiltd
