// SPDX-License-Identifier: MIT
#include "mqtt_link.hpp"

#include <cerrno>
#include <cstring>
#include <exception>

#include <sys/epoll.h>
#include <time.h>

#include "config.hpp"
#include "log.hpp"
#include "tilt/errno_text.hpp"
#include "tilt/message_text.hpp"

namespace tilt_mqtt {

namespace {

std::uint64_t monotonic_usec()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

void check(int rc, const std::string &what)
{
	if (rc != MOSQ_ERR_SUCCESS)
		throw config_error(what + ": " + mosquitto_strerror(rc));
}

tiltd::source_ptr add_timer(sd_event *e, std::uint64_t at_usec, sd_event_time_handler_t h, void *self,
			    const char *name)
{
	sd_event_source *s = nullptr;
	const int r = sd_event_add_time(e, &s, CLOCK_MONOTONIC, at_usec, 100000, h, self);
	if (r < 0)
		throw std::runtime_error(std::string("cannot add the ") + name + " timer: " + tilt::errno_text(-r));
	sd_event_source_set_description(s, name);
	return tiltd::source_ptr(s);
}

} // namespace

mqtt_link::mqtt_link(sd_event *e, mqtt_options o, callbacks cb)
	: event_(e), opt_(std::move(o)), cb_(std::move(cb)),
	  backoff_(opt_.reconnect_delay, opt_.reconnect_delay_max)
{
	// Clean session: nothing is sent to the bridge, so nothing needs keeping.
	m_.reset(mosquitto_new(opt_.client_id.c_str(), true, this));
	if (!m_)
		throw config_error("cannot create the MQTT client: " + tilt::errno_text(errno));
	mosquitto *m = m_.get();
	check(mosquitto_int_option(m, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311), "MQTT 3.1.1");
	if (!opt_.username.empty())
		check(mosquitto_username_pw_set(m, opt_.username.c_str(),
						opt_.password.empty() ? nullptr : opt_.password.c_str()),
		      "username " + tilt::quoted_text(opt_.username));
	// The will: if the bridge vanishes without a DISCONNECT (killed, crashed,
	// the link cut), the broker publishes "offline" for it, retained.
	check(mosquitto_will_set(m, opt_.will_topic.c_str(), 7, "offline", opt_.qos, true),
	      "the will on " + tilt::quoted_text(opt_.will_topic));
	if (!opt_.cafile.empty()) {
		check(mosquitto_tls_set(m, opt_.cafile.c_str(), nullptr,
					opt_.certfile.empty() ? nullptr : opt_.certfile.c_str(),
					opt_.keyfile.empty() ? nullptr : opt_.keyfile.c_str(), nullptr),
		      "TLS with cafile " + opt_.cafile +
			      (opt_.certfile.empty() ? "" : ", certfile " + opt_.certfile + ", keyfile " + opt_.keyfile));
		// The broker's certificate is verified, its name included.
		check(mosquitto_tls_opts_set(m, 1, nullptr, nullptr), "TLS peer verification");
		check(mosquitto_tls_insecure_set(m, false), "TLS host name verification");
	}
	mosquitto_connect_callback_set(m, on_connect);
	mosquitto_disconnect_callback_set(m, on_disconnect);
	mosquitto_log_callback_set(m, on_log);
	tick_ = add_timer(event_, monotonic_usec() + 1000000, on_tick, this, "mqtt-keepalive");
	sd_event_source_set_enabled(tick_.get(), SD_EVENT_ON);
}

mqtt_link::~mqtt_link()
{
	// The sources go before the client that owns the socket they watch.
	io_.reset();
	tick_.reset();
	retry_.reset();
	stop_timer_.reset();
}

std::string mqtt_link::where() const
{
	return opt_.host + ":" + std::to_string(opt_.port) + (opt_.cafile.empty() ? "" : " (TLS)");
}

void mqtt_link::start()
{
	attempt();
}

void mqtt_link::attempt()
{
	retry_.reset();
	state_ = state::connecting;
	log_debug("Connecting to " + where());
	int rc;
	if (first_attempt_) {
		// Non-blocking TCP connect (the name lookup does block).
		rc = mosquitto_connect_async(m_.get(), opt_.host.c_str(), opt_.port, opt_.keepalive);
		if (rc == MOSQ_ERR_INVAL) {
			cb_.fatal(exit_config, "cannot connect to " + where() + ": " + mosquitto_strerror(rc));
			return;
		}
		first_attempt_ = false;
	} else {
		rc = mosquitto_reconnect_async(m_.get());
	}
	settle(rc, errno);
}

void mqtt_link::step()
{
	const int rc = mosquitto_loop(m_.get(), 0, 1);
	settle(rc, errno);
}

void mqtt_link::settle(int rc, int err)
{
	if (state_ == state::stopped)
		return;
	if (refused_ != 0) {
		const int code = refused_;
		refused_ = 0;
		const std::string text = mosquitto_connack_string(code);
		if (code == 4 || code == 5) {
			cb_.fatal(exit_not_permitted,
				  "the broker " + where() + " refused the connection: " + text +
					  (opt_.username.empty()
						   ? " (no username given: set [broker] username and password_file)"
						   : " (username " + tilt::quoted_text(opt_.username) + ", password from " +
							     opt_.password_origin + ")"));
			return;
		}
		if (code == 1 || code == 2) {
			cb_.fatal(exit_config, "the broker " + where() + " refused the connection: " + text +
						       " (client id " + tilt::quoted_text(opt_.client_id) + ")");
			return;
		}
		log_warning("The broker " + where() + " refused the connection: " + text);
	}
	if (just_connected_) {
		just_connected_ = false;
		if (state_ != state::stopping) {
			state_ = state::connected;
			backoff_.reset();
			log_info("Connected to " + where() + " as " + tilt::quoted_text(opt_.client_id));
			cb_.connected();
			if (state_ == state::stopped)
				return;
		}
	}
	const int fd = mosquitto_socket(m_.get());
	if (rc != MOSQ_ERR_SUCCESS || fd < 0) {
		lost(rc, err);
		return;
	}
	watch(fd);
}

void mqtt_link::watch(int fd)
{
	const std::uint32_t events = EPOLLIN | (mosquitto_want_write(m_.get()) ? EPOLLOUT : 0u);
	if (io_ && io_fd_ == fd) {
		sd_event_source_set_io_events(io_.get(), events);
		return;
	}
	io_.reset();
	sd_event_source *s = nullptr;
	const int r = sd_event_add_io(event_, &s, fd, events, on_io, this);
	if (r < 0) {
		log_error("Cannot watch the MQTT socket: " + tilt::errno_text(-r));
		lost(MOSQ_ERR_ERRNO, -r);
		return;
	}
	sd_event_source_set_description(s, "mqtt-socket");
	io_.reset(s);
	io_fd_ = fd;
}

std::string mqtt_link::why(int rc, int err) const
{
	if (rc == MOSQ_ERR_ERRNO)
		return tilt::errno_text(err);
	if (rc == MOSQ_ERR_TLS && !last_error_.empty())
		return "TLS: " + last_error_;
	if (rc == MOSQ_ERR_SUCCESS)
		return last_error_.empty() ? "closed" : last_error_;
	return mosquitto_strerror(rc) + (last_error_.empty() ? std::string() : " (" + last_error_ + ")");
}

void mqtt_link::lost(int rc, int err)
{
	// The socket is closed, or will be by the next attempt: stop watching it
	// before its number can be reused.
	io_.reset();
	io_fd_ = -1;
	if (state_ == state::stopping) {
		finish_stop();
		return;
	}
	const std::string reason = why(rc, err);
	if (state_ == state::connected)
		log_warning("Connection to " + where() + " lost: " + reason);
	else
		log_warning("Cannot connect to " + where() + ": " + reason);
	last_error_.clear();
	state_ = state::waiting;
	const auto delay = backoff_.next();
	log_info("Next attempt in " + std::to_string(delay.count()) + " s");
	retry_ = add_timer(event_, monotonic_usec() + static_cast<std::uint64_t>(delay.count()) * 1000000u,
			   on_retry, this, "mqtt-reconnect");
}

bool mqtt_link::publish(const std::string &topic, const std::string &payload, bool retain)
{
	if (state_ != state::connected && state_ != state::stopping)
		return false;
	const int rc = mosquitto_publish(m_.get(), nullptr, topic.c_str(), static_cast<int>(payload.size()),
					 payload.data(), opt_.qos, retain);
	const int err = errno;
	if (rc != MOSQ_ERR_SUCCESS) {
		log_warning("Cannot publish on " + tilt::quoted_text(topic) + ": " + why(rc, err));
		if (rc == MOSQ_ERR_NO_CONN || rc == MOSQ_ERR_CONN_LOST || rc == MOSQ_ERR_ERRNO)
			settle(rc, err);
		return false;
	}
	// The write may have stopped half way (EAGAIN): wait for the socket.
	settle(MOSQ_ERR_SUCCESS, 0);
	return true;
}

void mqtt_link::stop(const std::string &topic, const std::string &payload, std::function<void()> done)
{
	stop_done_ = std::move(done);
	retry_.reset();
	if (state_ != state::connected) {
		finish_stop();
		return;
	}
	publish(topic, payload, true);
	state_ = state::stopping;
	stop_timer_ = add_timer(event_, monotonic_usec() + 3000000, on_stop_timeout, this, "mqtt-stop");
	// DISCONNECT goes after the message; once it is written libmosquitto
	// closes the socket (settle() then sees it gone and finishes).
	const int rc = mosquitto_disconnect(m_.get());
	settle(rc == MOSQ_ERR_NO_CONN ? MOSQ_ERR_NO_CONN : MOSQ_ERR_SUCCESS, errno);
}

void mqtt_link::finish_stop()
{
	if (state_ == state::stopped)
		return;
	state_ = state::stopped;
	io_.reset();
	io_fd_ = -1;
	retry_.reset();
	stop_timer_.reset();
	if (tick_)
		sd_event_source_set_enabled(tick_.get(), SD_EVENT_OFF);
	if (auto done = std::move(stop_done_))
		done();
}

// --- callbacks: record, never throw ----------------------------------------------

void mqtt_link::on_connect(mosquitto *, void *self, int rc) noexcept
{
	auto *l = static_cast<mqtt_link *>(self);
	if (rc == 0)
		l->just_connected_ = true;
	else
		l->refused_ = rc;
}

void mqtt_link::on_disconnect(mosquitto *, void *, int) noexcept
{
	// settle() sees the socket gone after the call that closed it.
}

void mqtt_link::on_log(mosquitto *, void *self, int level, const char *text) noexcept
{
	try {
		auto *l = static_cast<mqtt_link *>(self);
		if (level & (MOSQ_LOG_ERR | MOSQ_LOG_WARNING))
			l->last_error_ = text ? text : "";
		log_debug(std::string("libmosquitto: ") + (text ? text : ""));
	} catch (...) {
	}
}

int mqtt_link::on_io(sd_event_source *, int, uint32_t, void *self) noexcept
{
	try {
		static_cast<mqtt_link *>(self)->step();
	} catch (const std::exception &e) {
		log_error(std::string("MQTT: ") + e.what());
	} catch (...) {
	}
	return 0;
}

int mqtt_link::on_tick(sd_event_source *s, uint64_t, void *self) noexcept
{
	auto *l = static_cast<mqtt_link *>(self);
	try {
		// Keepalive (PINGREQ, and giving up on a broker that stopped answering
		// or a connect that never completes) and anything left to write.
		if (l->io_)
			l->step();
	} catch (const std::exception &e) {
		log_error(std::string("MQTT: ") + e.what());
	} catch (...) {
	}
	sd_event_source_set_time(s, monotonic_usec() + 1000000);
	sd_event_source_set_enabled(s, SD_EVENT_ON);
	return 0;
}

int mqtt_link::on_retry(sd_event_source *, uint64_t, void *self) noexcept
{
	try {
		static_cast<mqtt_link *>(self)->attempt();
	} catch (const std::exception &e) {
		log_error(std::string("MQTT: ") + e.what());
	} catch (...) {
	}
	return 0;
}

int mqtt_link::on_stop_timeout(sd_event_source *, uint64_t, void *self) noexcept
{
	auto *l = static_cast<mqtt_link *>(self);
	log_warning("The broker did not take the DISCONNECT within 3 s; closing");
	try {
		l->finish_stop();
	} catch (...) {
	}
	return 0;
}

} // namespace tilt_mqtt
