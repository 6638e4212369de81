// SPDX-License-Identifier: MIT
// Owners for libmosquitto: the library's init/cleanup pair and a client handle.
#pragma once

#include <memory>

#include <mosquitto.h>

namespace tilt_mqtt {

// mosquitto_lib_init() for the life of the program (main holds one).
class mosquitto_library {
public:
	mosquitto_library() { mosquitto_lib_init(); }
	~mosquitto_library() { mosquitto_lib_cleanup(); }
	mosquitto_library(const mosquitto_library &) = delete;
	mosquitto_library &operator=(const mosquitto_library &) = delete;
};

struct mosquitto_deleter {
	// Closes the socket without DISCONNECT: the broker then sends the will.
	void operator()(mosquitto *m) const { mosquitto_destroy(m); }
};
using mosquitto_ptr = std::unique_ptr<mosquitto, mosquitto_deleter>;

} // namespace tilt_mqtt
