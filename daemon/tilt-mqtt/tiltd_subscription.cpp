// SPDX-License-Identifier: MIT
#include "tiltd_subscription.hpp"

#include <cstring>
#include <exception>
#include <stdexcept>

#include "log.hpp"
#include "tilt/errno_text.hpp"
#include "tilt1_api.hpp"

namespace tilt_mqtt {

using tiltd::property_value;

namespace {

void check(int r, const char *what)
{
	if (r < 0)
		throw std::runtime_error(std::string(what) + ": " + tilt::errno_text(-r));
}

// One value of a basic signature into `out`; false for a signature this side
// does not keep.
int read_basic(sd_bus_message *m, char type, property_value &out)
{
	int r;
	switch (type) {
	case 'd': {
		double d = 0;
		r = sd_bus_message_read_basic(m, 'd', &d);
		out = d;
		return r;
	}
	case 'b': {
		int b = 0;
		r = sd_bus_message_read_basic(m, 'b', &b);
		out = b != 0;
		return r;
	}
	case 'u': {
		std::uint32_t u = 0;
		r = sd_bus_message_read_basic(m, 'u', &u);
		out = u;
		return r;
	}
	case 't': {
		std::uint64_t t = 0;
		r = sd_bus_message_read_basic(m, 't', &t);
		out = t;
		return r;
	}
	case 's': {
		const char *s = nullptr;
		r = sd_bus_message_read_basic(m, 's', &s);
		out = std::string(s ? s : "");
		return r;
	}
	default:
		return 0;
	}
}

} // namespace

tiltd_subscription::tiltd_subscription(sd_event *e, const std::string &address, bool user_bus,
				       callbacks cb)
	: event_(e), cb_(std::move(cb))
{
	sd_bus *b = nullptr;
	if (!address.empty()) {
		check(sd_bus_new(&b), "cannot allocate a bus connection");
		bus_.reset(b);
		check(sd_bus_set_address(b, address.c_str()), "bad bus address");
		check(sd_bus_set_bus_client(b, 1), "cannot make a bus client");
		check(sd_bus_start(b), ("cannot connect to the bus at " + address).c_str());
	} else {
		check(user_bus ? sd_bus_open_user(&b) : sd_bus_open_system(&b),
		      user_bus ? "cannot connect to the user bus" : "cannot connect to the system bus");
		bus_.reset(b);
	}
	check(sd_bus_attach_event(b, e, SD_EVENT_PRIORITY_NORMAL), "cannot attach the bus to the event loop");

	sd_bus_slot *s = nullptr;
	// The local Disconnected message reaches filters: the bus is gone.
	check(sd_bus_add_filter(b, &s, on_filter, this), "cannot watch the bus connection");
	filter_slot_.reset(s);
	// tiltd's signals; the bus delivers only those of the name's owner.
	check(sd_bus_match_signal_async(b, &s, tilt1::bus_name, tilt1::object_path,
					"org.freedesktop.DBus.Properties", "PropertiesChanged",
					on_properties_changed, nullptr, this),
	      "cannot subscribe to tiltd's PropertiesChanged");
	changed_slot_.reset(s);
	check(sd_bus_add_match_async(b, &s,
				     "type='signal',sender='org.freedesktop.DBus',path='/org/freedesktop/DBus',"
				     "interface='org.freedesktop.DBus',member='NameOwnerChanged',arg0='org.tiltd.Tilt1'",
				     on_owner_changed, nullptr, this),
	      "cannot follow org.tiltd.Tilt1's owner");
	owner_slot_.reset(s);
	// After the matches (the bus handles a connection's messages in order): a
	// signal sent after the snapshot is not missed.
	request_snapshot();
}

void tiltd_subscription::request_snapshot()
{
	snapshot_call_.reset();
	sd_bus_message *m = nullptr;
	int r = sd_bus_message_new_method_call(bus_.get(), &m, tilt1::bus_name, tilt1::object_path,
					       tilt1::main_interface, "GetSnapshot");
	tiltd::message_ptr call(m);
	if (r >= 0)
		// Reading must not start tiltd by bus activation; it comes when it comes.
		r = sd_bus_message_set_auto_start(m, 0);
	sd_bus_slot *s = nullptr;
	if (r >= 0)
		r = sd_bus_call_async(bus_.get(), &s, m, on_snapshot, this, 10 * 1000000);
	if (r < 0) {
		log_warning("Cannot ask tiltd for its snapshot: " + tilt::errno_text(-r));
		return;
	}
	snapshot_call_.reset(s);
}

int tiltd_subscription::read_dict(sd_bus_message *m)
{
	int r = sd_bus_message_enter_container(m, 'a', "{sv}");
	if (r < 0)
		return r;
	while ((r = sd_bus_message_enter_container(m, 'e', "sv")) > 0) {
		const char *name = nullptr;
		r = sd_bus_message_read_basic(m, 's', &name);
		if (r < 0)
			return r;
		const auto *p = tilt1::find_property(tilt1::main_interface, name ? name : "");
		const char *contents = nullptr;
		r = sd_bus_message_peek_type(m, nullptr, &contents);
		if (r < 0)
			return r;
		property_value v;
		if (p && contents && std::strcmp(contents, p->signature) == 0 && std::strlen(contents) == 1 &&
		    std::strchr("dbuts", contents[0])) {
			r = sd_bus_message_enter_container(m, 'v', contents);
			if (r >= 0)
				r = read_basic(m, contents[0], v);
			if (r >= 0)
				r = sd_bus_message_exit_container(m);
			if (r < 0)
				return r;
			values_[p->id] = std::move(v);
		} else {
			r = sd_bus_message_skip(m, "v");
			if (r < 0)
				return r;
		}
		r = sd_bus_message_exit_container(m);
		if (r < 0)
			return r;
	}
	if (r < 0)
		return r;
	return sd_bus_message_exit_container(m);
}

int tiltd_subscription::on_properties_changed(sd_bus_message *m, void *self, sd_bus_error *) noexcept
{
	auto *t = static_cast<tiltd_subscription *>(self);
	try {
		const char *interface = nullptr;
		if (sd_bus_message_read_basic(m, 's', &interface) < 0 || !interface ||
		    std::strcmp(interface, tilt1::main_interface) != 0)
			return 0;
		const int r = t->read_dict(m);
		if (r < 0) {
			log_warning("Ignoring a malformed PropertiesChanged from tiltd: " + tilt::errno_text(-r));
			return 0;
		}
		// A signal before the snapshot's answer: the values so far are kept,
		// the snapshot completes them.
		if (t->present_)
			t->cb_.changed();
	} catch (const std::exception &e) {
		log_error(std::string("PropertiesChanged: ") + e.what());
	} catch (...) {
	}
	return 0;
}

int tiltd_subscription::on_owner_changed(sd_bus_message *m, void *self, sd_bus_error *) noexcept
{
	auto *t = static_cast<tiltd_subscription *>(self);
	try {
		const char *name = nullptr, *old_owner = nullptr, *new_owner = nullptr;
		if (sd_bus_message_read(m, "sss", &name, &old_owner, &new_owner) < 0)
			return 0;
		if (new_owner && *new_owner) {
			log_info("tiltd appeared on the bus");
			t->request_snapshot();
		} else {
			log_warning("tiltd left the bus");
			t->snapshot_call_.reset();
			t->values_ = {};
			t->present_ = false;
			t->known_ = true;
			t->cb_.changed();
		}
	} catch (const std::exception &e) {
		log_error(std::string("NameOwnerChanged: ") + e.what());
	} catch (...) {
	}
	return 0;
}

int tiltd_subscription::on_snapshot(sd_bus_message *m, void *self, sd_bus_error *) noexcept
{
	auto *t = static_cast<tiltd_subscription *>(self);
	try {
		t->snapshot_call_.reset();
		if (const sd_bus_error *err = sd_bus_message_get_error(m)) {
			// Not there (yet): NameOwnerChanged says when it comes.
			if (!t->known_ || t->present_)
				log_info(std::string("tiltd is not on the bus (") + (err->name ? err->name : "?") +
					 "); waiting for it");
			t->present_ = false;
			t->known_ = true;
			t->cb_.changed();
			return 0;
		}
		const int r = t->read_dict(m);
		if (r < 0) {
			log_warning("Ignoring a malformed snapshot from tiltd: " + tilt::errno_text(-r));
			return 0;
		}
		t->present_ = true;
		t->known_ = true;
		t->cb_.changed();
	} catch (const std::exception &e) {
		log_error(std::string("GetSnapshot: ") + e.what());
	} catch (...) {
	}
	return 0;
}

int tiltd_subscription::on_filter(sd_bus_message *m, void *self, sd_bus_error *) noexcept
{
	auto *t = static_cast<tiltd_subscription *>(self);
	try {
		if (sd_bus_message_is_signal(m, "org.freedesktop.DBus.Local", "Disconnected") > 0)
			t->cb_.bus_lost("the bus connection was closed");
	} catch (...) {
	}
	return 0;
}

} // namespace tilt_mqtt
