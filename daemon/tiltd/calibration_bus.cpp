// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1.Calibration. The D-Bus policy already limits these methods to
// root and group tilt; each method checks the sender's credentials again, so a
// permissive or missing policy file does not open calibration to everyone.
#include <grp.h>
#include <unistd.h>

#include <system_error>

#include "bus.hpp"
#include "bus_guard.hpp"
#include "log.hpp"
#include "manager.hpp"
#include "tilt/errno_text.hpp"

namespace tiltd {

namespace {

manager &mgr(void *userdata) { return *static_cast<manager *>(userdata); }

// A method on the service, then the properties it changed are announced.
template <class F>
int on_service(void *userdata, F &&f)
{
	struct announce {
		manager &m;
		~announce()
		{
			try {
				m.changed();
			} catch (...) {
				log_error("Failed to announce the changed properties");
			}
		}
	} a{mgr(userdata)};
	return f(a.m.calibration());
}

// Capture's reply body: a{sv} Position, Samples, Temperature, AccelX/Y/Z, NoiseRms.
int append_capture_result(sd_bus_message *m, const std::string &position, const tilt::capture_result &r,
			  double noise_mg)
{
	const std::pair<const char *, property_value> entries[] = {
		{"Position", position},
		{"Samples", static_cast<std::uint32_t>(r.samples)},
		{"Temperature", r.temperature.value()},
		{"AccelX", r.mean[0].value()},
		{"AccelY", r.mean[1].value()},
		{"AccelZ", r.mean[2].value()},
		{"NoiseRms", noise_mg},
	};
	int ret = sd_bus_message_open_container(m, 'a', "{sv}");
	for (const auto &[key, value] : entries)
		if (ret >= 0)
			ret = append_entry(m, key, value);
	return ret < 0 ? ret : sd_bus_message_close_container(m);
}

// The Capture call waiting for its capture.
class bus_capture_reply final : public capture_reply {
public:
	explicit bus_capture_reply(sd_bus_message *call) : call_(ref_message(call)) {}

	void done(const std::string &position, const tilt::capture_result &r, double noise_mg) override
	{
		sd_bus_message *m = nullptr;
		int ret = sd_bus_message_new_method_return(call_.get(), &m);
		message_ptr out(m);
		if (ret >= 0)
			ret = append_capture_result(out.get(), position, r, noise_mg);
		if (ret >= 0)
			ret = sd_bus_send(nullptr, out.get(), nullptr);
		if (ret < 0)
			log_warning("Failed to reply to Capture: " + tilt::errno_text(ret) + ", ignoring");
	}

	void failed(const char *error_name, const std::string &message) override
	{
		const int ret = sd_bus_reply_method_errorf(call_.get(), error_name, "%s", message.c_str());
		if (ret < 0)
			log_warning("Failed to reply to Capture: " + tilt::errno_text(ret) + ", ignoring");
	}

private:
	message_ptr call_;
};

// Root, the daemon's own user (a private test bus: that user could ptrace us
// anyway) or a member of group tilt.
void check_sender(sd_bus_message *msg)
{
	sd_bus_creds *c = nullptr;
	int r = sd_bus_query_sender_creds(msg,
					  SD_BUS_CREDS_EUID | SD_BUS_CREDS_EGID |
						  SD_BUS_CREDS_SUPPLEMENTARY_GIDS | SD_BUS_CREDS_AUGMENT,
					  &c);
	creds_ptr creds(c);
	if (r < 0)
		throw bus_error(error::access_denied, "cannot read the caller's credentials");
	uid_t euid = 0;
	if (sd_bus_creds_get_euid(c, &euid) < 0)
		throw bus_error(error::access_denied, "the caller's user is unknown");
	if (euid == 0 || euid == geteuid())
		return;
	const group *g = getgrnam("tilt");
	if (g) {
		gid_t egid = 0;
		if (sd_bus_creds_get_egid(c, &egid) >= 0 && egid == g->gr_gid)
			return;
		const gid_t *gids = nullptr;
		const int n = sd_bus_creds_get_supplementary_gids(c, &gids);
		for (int i = 0; i < n; ++i)
			if (gids[i] == g->gr_gid)
				return;
	}
	throw bus_error(error::access_denied,
			"calibration needs root or membership of group tilt (uid " + std::to_string(euid) + ")");
}

int method_capture(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const char *position = nullptr;
		std::uint32_t samples = 0;
		int r = sd_bus_message_read(msg, "su", &position, &samples);
		if (r < 0)
			return r;
		return on_service(userdata, [&](calibration_service &c) {
			c.capture(position, samples, std::make_unique<bus_capture_reply>(msg));
			return 1; // the reply follows when the capture completes
		});
	});
}

int method_cancel(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		return on_service(userdata, [&](calibration_service &c) {
			c.cancel_capture();
			return sd_bus_reply_method_return(msg, "");
		});
	});
}

int method_compute(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const char *method = nullptr;
		int r = sd_bus_message_read(msg, "s", &method);
		if (r < 0)
			return r;
		return on_service(userdata, [&](calibration_service &c) {
			return sd_bus_reply_method_return(msg, "s", c.compute(method).c_str());
		});
	});
}

int method_inspect(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const std::string json = mgr(userdata).calibration().inspect();
		return sd_bus_reply_method_return(msg, "s", json.c_str());
	});
}

int method_commit(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		return on_service(userdata, [&](calibration_service &c) {
			c.commit();
			return sd_bus_reply_method_return(msg, "");
		});
	});
}

int method_reset(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		int factory = 0;
		int r = sd_bus_message_read(msg, "b", &factory);
		if (r < 0)
			return r;
		return on_service(userdata, [&](calibration_service &c) {
			c.reset(factory != 0);
			return sd_bus_reply_method_return(msg, "");
		});
	});
}

int method_export(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const std::string json = mgr(userdata).calibration().export_calibration();
		return sd_bus_reply_method_return(msg, "s", json.c_str());
	});
}

int method_import(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const char *text = nullptr;
		int r = sd_bus_message_read(msg, "s", &text);
		if (r < 0)
			return r;
		return on_service(userdata, [&](calibration_service &c) {
			c.import_calibration(text);
			return sd_bus_reply_method_return(msg, "");
		});
	});
}

int method_reset_offset_tracking(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		mgr(userdata).reset_offset_tracking();
		mgr(userdata).changed();
		return sd_bus_reply_method_return(msg, "");
	});
}

const sd_bus_vtable *calibration_vtable()
{
	static const std::vector<sd_bus_vtable> table = [] {
		const sd_bus_vtable methods[] = {
			SD_BUS_VTABLE_START(0),
			SD_BUS_METHOD_WITH_ARGS("Capture", SD_BUS_ARGS("s", position, "u", samples),
						SD_BUS_RESULT("a{sv}", result), method_capture,
						SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD("CancelCapture", "", "", method_cancel, SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD_WITH_ARGS("Compute", SD_BUS_ARGS("s", method), SD_BUS_RESULT("s", calibration),
						method_compute, SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD_WITH_ARGS("Inspect", SD_BUS_NO_ARGS, SD_BUS_RESULT("s", calibration),
						method_inspect, SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD("Commit", "", "", method_commit, SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD_WITH_ARGS("Reset", SD_BUS_ARGS("b", factory), SD_BUS_NO_RESULT, method_reset,
						SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD_WITH_ARGS("Export", SD_BUS_NO_ARGS, SD_BUS_RESULT("s", calibration),
						method_export, SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD_WITH_ARGS("Import", SD_BUS_ARGS("s", calibration), SD_BUS_NO_RESULT,
						method_import, SD_BUS_VTABLE_UNPRIVILEGED),
			SD_BUS_METHOD("ResetOffsetTracking", "", "", method_reset_offset_tracking,
				      SD_BUS_VTABLE_UNPRIVILEGED),
		};
		const sd_bus_vtable signal =
			SD_BUS_SIGNAL_WITH_ARGS("CaptureProgress", SD_BUS_ARGS("s", position, "u", done, "u", total), 0);
		const sd_bus_vtable end = SD_BUS_VTABLE_END;
		std::vector<sd_bus_vtable> v(std::begin(methods), std::end(methods));
		for (const auto &e : property_vtable(tilt1::calibration_interface))
			v.push_back(e);
		v.push_back(signal);
		v.push_back(end);
		return v;
	}();
	return table.data();
}

} // namespace

slot_ptr add_calibration_object(sd_bus *b, manager &m)
{
	sd_bus_slot *slot = nullptr;
	const int r = sd_bus_add_object_vtable(b, &slot, tilt1::object_path, tilt1::calibration_interface,
					       calibration_vtable(), &m);
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), "Failed to add org.tiltd.Tilt1.Calibration");
	return slot_ptr(slot);
}

} // namespace tiltd
