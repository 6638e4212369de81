// SPDX-License-Identifier: MIT
// tilt-mqtt: tiltd's readings from the bus to an MQTT broker. main only parses
// the command line, reads the settings and the credentials, and runs the loop.
//
// Exit codes: 0 stopped (SIGTERM, SIGINT); 1 failed (the bus went away, a
// resource); 2 bad command line, settings, credentials or TLS files; 4 the
// broker refused the username or password.
#include <csignal>
#include <cstdlib>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include "bridge.hpp"
#include "config.hpp"
#include "credentials.hpp"
#include "log.hpp"
#include "mosquitto_handles.hpp"
#include "sd_handles.hpp"
#include "tilt/errno_text.hpp"

namespace {

std::string host_name()
{
	char buf[256] = {};
	if (gethostname(buf, sizeof buf - 1) != 0 || !buf[0])
		return "localhost";
	return buf;
}

int on_stop_signal(sd_event_source *, const struct signalfd_siginfo *, void *self) noexcept
{
	try {
		static_cast<tilt_mqtt::bridge *>(self)->stop();
	} catch (...) {
		std::_Exit(1);
	}
	return 0;
}

} // namespace

int main(int argc, char **argv)
{
	using namespace tilt_mqtt;
	CLI::App app{"tilt-mqtt: tiltd's inclination readings (org.tiltd.Tilt1) to an MQTT broker"};
	std::string config_path = default_config_path;
	std::string bus = "system";
	std::string bus_address;
	bool verbose = false;
	app.add_option("--config", config_path, "Configuration file (INI)")->capture_default_str();
	app.add_option("--bus", bus, "Bus tiltd is on")
		->check(CLI::IsMember({"system", "session"}))
		->capture_default_str();
	app.add_option("--bus-address", bus_address, "Read tiltd on the bus at this address (tests)");
	app.add_flag("-v,--verbose", verbose, "Log debug messages (libmosquitto's too)");
	app.footer("Topics: <prefix>/reading (JSON), <prefix>/status (online/offline). Secrets: a "
		   "password_file or keyfile without '/' is a systemd credential in "
		   "$CREDENTIALS_DIRECTORY. Exit codes: 0 stopped, 1 failed, 2 bad settings, 4 the "
		   "broker refused the credentials. See tilt-mqtt(8).");
	try {
		app.parse(argc, argv);
	} catch (const CLI::ParseError &e) {
		const int rc = app.exit(e);
		return rc == 0 ? 0 : 2;
	}
	if (verbose)
		log_set_max_priority(LOG_DEBUG);

	settings s;
	mqtt_options o;
	try {
		s = load_settings(config_path, host_name());
		const char *creds = std::getenv("CREDENTIALS_DIRECTORY");
		o.host = s.broker.host;
		o.port = static_cast<int>(s.broker.port);
		o.client_id = s.broker.client_id;
		o.keepalive = static_cast<int>(s.broker.keepalive);
		o.username = s.broker.username;
		if (!s.broker.password_file.empty()) {
			o.password_origin = credential_path(s.broker.password_file, creds);
			o.password = read_password(o.password_origin);
		}
		o.cafile = s.tls.cafile;
		o.certfile = s.tls.certfile;
		if (!s.tls.keyfile.empty())
			o.keyfile = credential_path(s.tls.keyfile, creds);
		o.qos = s.publish.qos;
		o.will_topic = status_topic(s.publish);
		o.reconnect_delay = std::chrono::seconds(s.broker.reconnect_delay);
		o.reconnect_delay_max = std::chrono::seconds(s.broker.reconnect_delay_max);
	} catch (const config_error &e) {
		log_error(e.what());
		return 2;
	}

	const mosquitto_library library;
	try {
		sd_event *e = nullptr;
		if (const int r = sd_event_default(&e); r < 0) {
			log_error("Cannot allocate the event loop: " + tilt::errno_text(-r));
			return 1;
		}
		const tiltd::event_ptr event(e);
		bridge b(e, s, std::move(o), {bus_address, bus == "session"});

		// SIGTERM and SIGINT stop cleanly ("offline", DISCONNECT): blocked so
		// sd-event's signalfd reads them.
		sigset_t mask;
		sigemptyset(&mask);
		sigaddset(&mask, SIGTERM);
		sigaddset(&mask, SIGINT);
		sigprocmask(SIG_BLOCK, &mask, nullptr);
		tiltd::source_ptr sources[2];
		int i = 0;
		for (int sig : {SIGTERM, SIGINT}) {
			sd_event_source *src = nullptr;
			if (const int r = sd_event_add_signal(e, &src, sig, on_stop_signal, &b); r < 0) {
				log_error("Cannot watch a signal: " + tilt::errno_text(-r));
				return 1;
			}
			sources[i++].reset(src);
		}
		b.start();
		sd_notify(0, "READY=1");
		const int rc = sd_event_loop(e);
		if (rc < 0) {
			log_error("Event loop failed: " + tilt::errno_text(-rc));
			return 1;
		}
		return rc;
	} catch (const config_error &e) {
		log_error(e.what());
		return 2;
	} catch (const std::exception &e) {
		log_error(e.what());
		return 1;
	}
}
