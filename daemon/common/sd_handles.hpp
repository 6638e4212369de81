// SPDX-License-Identifier: MIT
// Owners for the sd-bus/sd-event handles tiltd and tilt-mqtt hold: each releases its handle the
// way systemd's own _cleanup_ helpers do.
#pragma once

#include <memory>

#include <systemd/sd-bus.h>
#include <systemd/sd-event.h>

#include "tilt/unique_fd.hpp"

namespace tiltd {

struct bus_deleter {
	// Flush queued replies and signals before the connection goes.
	void operator()(sd_bus *b) const { sd_bus_flush_close_unref(b); }
};
struct event_deleter {
	void operator()(sd_event *e) const { sd_event_unref(e); }
};
struct source_deleter {
	// Disabled first: a source may be referenced elsewhere and must not fire.
	void operator()(sd_event_source *s) const { sd_event_source_disable_unref(s); }
};
struct slot_deleter {
	void operator()(sd_bus_slot *s) const { sd_bus_slot_unref(s); }
};
struct message_deleter {
	void operator()(sd_bus_message *m) const { sd_bus_message_unref(m); }
};
struct creds_deleter {
	void operator()(sd_bus_creds *c) const { sd_bus_creds_unref(c); }
};

using bus_ptr = std::unique_ptr<sd_bus, bus_deleter>;
using event_ptr = std::unique_ptr<sd_event, event_deleter>;
using source_ptr = std::unique_ptr<sd_event_source, source_deleter>;
using slot_ptr = std::unique_ptr<sd_bus_slot, slot_deleter>;
using message_ptr = std::unique_ptr<sd_bus_message, message_deleter>;
using creds_ptr = std::unique_ptr<sd_bus_creds, creds_deleter>;

// Takes a new reference: for messages kept past their callback (async replies).
inline message_ptr ref_message(sd_bus_message *m) { return message_ptr(sd_bus_message_ref(m)); }

using tilt::unique_fd;

} // namespace tiltd
