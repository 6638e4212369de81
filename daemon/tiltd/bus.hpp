// SPDX-License-Identifier: MIT
// tiltd's bus connection (as timesyncd-bus.c is timesyncd's): connecting and
// attaching to the event loop, the object /org/tiltd/Tilt1 with both interfaces
// (org.tiltd.Tilt1 here, org.tiltd.Tilt1.Calibration's methods in
// calibration_bus.cpp), the bus name, and the signals. The property vtables, the
// getters, GetSnapshot and PropertiesChanged are all built from tilt1::properties.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "property_values.hpp"
#include "sd_handles.hpp"
#include "tilt/capture.hpp"

namespace tiltd {

class manager;

enum class bus_kind { system, session, address };

class bus {
public:
	// Connects (throws std::system_error) and attaches to the loop.
	bus(bus_kind kind, const std::string &address, sd_event *event);
	bus(const bus &) = delete;
	bus &operator=(const bus &) = delete;

	// Registers both interfaces of the object for `m`.
	void add_objects(manager &m);
	// Takes org.tiltd.Tilt1; after the objects, so no call finds them missing.
	void request_name();

	// One PropertiesChanged per interface for the properties in `props`, with
	// their values from `values`. Errors are logged: a client's problem must not
	// stop the daemon.
	void emit_properties_changed(const property_values &values, std::uint32_t props);
	void emit_capture_progress(const std::string &position, std::size_t done, std::size_t total);

	[[nodiscard]] sd_bus *get() const { return bus_.get(); }

private:
	bus_ptr bus_;
	std::vector<slot_ptr> slots_;
};

// The vtable entries of tilt1::properties on `interface` (their getter reads
// manager::property()), without start and end.
[[nodiscard]] std::vector<sd_bus_vtable> property_vtable(const char *interface);

// Registers org.tiltd.Tilt1.Calibration (calibration_bus.cpp).
[[nodiscard]] slot_ptr add_calibration_object(sd_bus *b, manager &m);

} // namespace tiltd
