// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1: the reading properties and GetSnapshot. Properties answer with
// the values last published (what PropertiesChanged announced, within the
// deadband of the live reading); GetSnapshot answers with the live reading.
#include "bus.hpp"

#include <cerrno>
#include <system_error>

#include "bus_guard.hpp"
#include "log.hpp"
#include "manager.hpp"
#include "tilt/errno_text.hpp"

namespace tiltd {

namespace {

void check(int r, const char *what)
{
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), what);
}

manager &mgr(void *userdata) { return *static_cast<manager *>(userdata); }

int get_property(sd_bus *, const char *, const char *interface, const char *name, sd_bus_message *reply,
		 void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		const auto *p = tilt1::find_property(interface, name);
		return p ? append_value(reply, mgr(userdata).property(p->id)) : -ENOENT;
	});
}

int method_get_snapshot(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		sd_bus_message *r = nullptr;
		int ret = sd_bus_message_new_method_return(msg, &r);
		if (ret < 0)
			return ret;
		message_ptr reply(r);
		ret = append_dict(r, mgr(userdata).snapshot(), tilt1::interface_properties(tilt1::main_interface));
		return ret < 0 ? ret : sd_bus_send(nullptr, r, nullptr);
	});
}

// Measure(d accuracy_deg, u timeout_s): answered later, by measure_service.
int method_measure(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		double accuracy = 0.0;
		std::uint32_t timeout = 0;
		const int r = sd_bus_message_read(msg, "du", &accuracy, &timeout);
		if (r < 0)
			return r;
		mgr(userdata).measures().start(msg, accuracy, timeout);
		return 1;
	});
}

const sd_bus_vtable *main_vtable()
{
	static const std::vector<sd_bus_vtable> table = [] {
		const sd_bus_vtable start = SD_BUS_VTABLE_START(0);
		const sd_bus_vtable snapshot =
			SD_BUS_METHOD_WITH_ARGS("GetSnapshot", SD_BUS_NO_ARGS, SD_BUS_RESULT("a{sv}", snapshot),
						method_get_snapshot, SD_BUS_VTABLE_UNPRIVILEGED);
		const sd_bus_vtable measure = SD_BUS_METHOD_WITH_ARGS(
			"Measure", SD_BUS_ARGS("d", accuracy_deg, "u", timeout_s),
			SD_BUS_RESULT("d", pitch, "d", roll, "d", accuracy, "d", temperature, "u", samples),
			method_measure, SD_BUS_VTABLE_UNPRIVILEGED);
		const sd_bus_vtable measure_progress = SD_BUS_SIGNAL_WITH_ARGS(
			"MeasureProgress",
			SD_BUS_ARGS("d", accuracy, "d", target, "u", samples, "b", stationary), 0);
		const sd_bus_vtable end = SD_BUS_VTABLE_END;
		std::vector<sd_bus_vtable> v{start};
		for (const auto &e : property_vtable(tilt1::main_interface))
			v.push_back(e);
		v.push_back(snapshot);
		v.push_back(measure);
		v.push_back(measure_progress);
		v.push_back(end);
		return v;
	}();
	return table.data();
}

} // namespace

std::vector<sd_bus_vtable> property_vtable(const char *interface)
{
	std::vector<sd_bus_vtable> v;
	for (const auto &p : tilt1::properties)
		if (std::string_view(interface) == p.interface) {
			const sd_bus_vtable e = SD_BUS_PROPERTY(p.name, p.signature, get_property, 0,
								SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE);
			v.push_back(e);
		}
	return v;
}

bus::bus(bus_kind kind, const std::string &address, sd_event *event)
{
	// The description names the bus's own event sources ("bus-input", ...).
	static constexpr const char *description = "bus";
	sd_bus *b = nullptr;
	switch (kind) {
	case bus_kind::system:
		check(sd_bus_open_system_with_description(&b, description), "Failed to connect to the system bus");
		bus_.reset(b);
		break;
	case bus_kind::session:
		check(sd_bus_open_user_with_description(&b, description), "Failed to connect to the session bus");
		bus_.reset(b);
		break;
	case bus_kind::address:
		check(sd_bus_new(&b), "Failed to allocate a bus");
		bus_.reset(b);
		check(sd_bus_set_description(b, description), "Failed to name the bus");
		check(sd_bus_set_address(b, address.c_str()), "Invalid bus address");
		check(sd_bus_set_bus_client(b, 1), "Failed to set up the bus client");
		check(sd_bus_start(b), "Failed to connect to the bus");
		break;
	}
	check(sd_bus_set_exit_on_disconnect(b, 1), "Failed to set exit on disconnect");
	check(sd_bus_attach_event(b, event, SD_EVENT_PRIORITY_NORMAL), "Failed to attach the bus");
}

void bus::add_objects(manager &m)
{
	sd_bus_slot *slot = nullptr;
	check(sd_bus_add_object_vtable(bus_.get(), &slot, tilt1::object_path, tilt1::main_interface,
				       main_vtable(), &m),
	      "Failed to add org.tiltd.Tilt1");
	slots_.emplace_back(slot);
	slots_.push_back(add_calibration_object(bus_.get(), m));
}

void bus::request_name()
{
	check(sd_bus_request_name(bus_.get(), tilt1::bus_name, 0),
	      "Failed to acquire the bus name org.tiltd.Tilt1");
}

void bus::emit_properties_changed(const property_values &values, std::uint32_t props)
{
	// The same signal as sd_bus_emit_properties_changed_strv() at a fraction of
	// its cost: that one looks every property up in the object tree and calls
	// its getter, and the reading goes out 10 times a second.
	for (const char *interface : {tilt1::main_interface, tilt1::calibration_interface}) {
		const std::uint32_t mask = props & tilt1::interface_properties(interface);
		if (mask == 0)
			continue;
		sd_bus_message *raw = nullptr;
		int r = sd_bus_message_new_signal(bus_.get(), &raw, tilt1::object_path,
						  "org.freedesktop.DBus.Properties", "PropertiesChanged");
		message_ptr msg(raw);
		if (r >= 0)
			r = sd_bus_message_append_basic(raw, 's', interface);
		if (r >= 0)
			r = append_dict(raw, values, mask);
		if (r >= 0)
			r = sd_bus_message_append_strv(raw, nullptr);
		if (r >= 0)
			r = sd_bus_send(bus_.get(), raw, nullptr);
		if (r < 0)
			log_warning("Failed to emit PropertiesChanged: " + tilt::errno_text(r) + ", ignoring");
	}
}

void bus::emit_capture_progress(const std::string &position, std::size_t done, std::size_t total)
{
	const int r = sd_bus_emit_signal(bus_.get(), tilt1::object_path, tilt1::calibration_interface,
					 "CaptureProgress", "suu", position.c_str(),
					 static_cast<std::uint32_t>(done), static_cast<std::uint32_t>(total));
	if (r < 0)
		log_warning("Failed to emit CaptureProgress: " + tilt::errno_text(r) + ", ignoring");
}

} // namespace tiltd
