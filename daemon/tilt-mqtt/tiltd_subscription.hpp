// SPDX-License-Identifier: MIT
// The bus side: tiltd's readings as a client sees them. Subscribes to
// org.tiltd.Tilt1's PropertiesChanged, fetches GetSnapshot when tiltd appears
// (at start and after every restart of tiltd, followed through NameOwnerChanged),
// and keeps the values of the main interface's properties. Reading needs no
// privilege: the bus policy lets anyone read tiltd.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "property_values.hpp"
#include "sd_handles.hpp"

namespace tilt_mqtt {

class tiltd_subscription {
public:
	struct callbacks {
		std::function<void()> changed;      // values() or present() changed
		std::function<void(const std::string &why)> bus_lost; // the connection closed
	};

	// `address` empty: the system bus (or the user's with `user_bus`).
	// Throws std::runtime_error when the bus cannot be reached.
	tiltd_subscription(sd_event *e, const std::string &address, bool user_bus, callbacks cb);

	[[nodiscard]] const tiltd::property_values &values() const { return values_; }
	// tiltd is on the bus and its snapshot has arrived.
	[[nodiscard]] bool present() const { return present_; }
	// Whether the bus has answered yet (present() is meaningful).
	[[nodiscard]] bool known() const { return known_; }

private:
	static int on_properties_changed(sd_bus_message *m, void *self, sd_bus_error *) noexcept;
	static int on_owner_changed(sd_bus_message *m, void *self, sd_bus_error *) noexcept;
	static int on_snapshot(sd_bus_message *m, void *self, sd_bus_error *) noexcept;
	static int on_filter(sd_bus_message *m, void *self, sd_bus_error *) noexcept;

	void request_snapshot();
	// Reads a{sv} of the main interface into values_; unknown keys and values
	// of another type are skipped. Returns a negative errno on a bad message.
	int read_dict(sd_bus_message *m);

	sd_event *event_;
	callbacks cb_;
	tiltd::bus_ptr bus_;
	tiltd::slot_ptr changed_slot_;
	tiltd::slot_ptr owner_slot_;
	tiltd::slot_ptr filter_slot_;
	tiltd::slot_ptr snapshot_call_;
	tiltd::property_values values_;
	bool present_ = false;
	bool known_ = false;
};

} // namespace tilt_mqtt
