// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1.Calibration. The D-Bus policy already limits these methods to
// root and group tilt; each method checks the sender's credentials again, so a
// permissive or missing policy file does not open calibration to everyone.
#include <grp.h>
#include <unistd.h>

#include <system_error>

#include "bus.hpp"
#include "manager.hpp"

namespace tiltd {

namespace {

manager &mgr(void *userdata) { return *static_cast<manager *>(userdata); }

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
		throw bus_error(error_access_denied, "cannot read the caller's credentials");
	uid_t euid = 0;
	if (sd_bus_creds_get_euid(c, &euid) < 0)
		throw bus_error(error_access_denied, "the caller's user is unknown");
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
	throw bus_error(error_access_denied,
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
		mgr(userdata).capture(msg, position, samples);
		return 1; // the reply follows when the capture completes
	});
}

int method_cancel(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		mgr(userdata).cancel_capture();
		return sd_bus_reply_method_return(msg, "");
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
		const std::string json = mgr(userdata).compute(method);
		return sd_bus_reply_method_return(msg, "s", json.c_str());
	});
}

int method_inspect(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const std::string json = mgr(userdata).inspect();
		return sd_bus_reply_method_return(msg, "s", json.c_str());
	});
}

int method_commit(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		mgr(userdata).commit();
		return sd_bus_reply_method_return(msg, "");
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
		mgr(userdata).reset(factory != 0);
		return sd_bus_reply_method_return(msg, "");
	});
}

int method_export(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		check_sender(msg);
		const std::string json = mgr(userdata).export_calibration();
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
		mgr(userdata).import_calibration(text);
		return sd_bus_reply_method_return(msg, "");
	});
}

int get_captures(sd_bus *, const char *, const char *, const char *, sd_bus_message *reply,
		 void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		int r = sd_bus_message_open_container(reply, 'a', "(sudd)");
		for (const auto &c : mgr(userdata).captures()) {
			if (r < 0)
				break;
			double sum = 0.0;
			const unsigned n = c.accel_axes < 3 ? c.accel_axes : 3;
			for (unsigned i = 0; i < n; ++i)
				sum += c.noise_rms[i].value() * c.noise_rms[i].value();
			r = sd_bus_message_append(reply, "(sudd)", tilt::to_string(c.where).c_str(),
						  static_cast<std::uint32_t>(c.samples), c.temperature.value(),
						  n ? std::sqrt(sum / n) : 0.0);
		}
		if (r >= 0)
			r = sd_bus_message_close_container(reply);
		return r;
	});
}

int get_capturing(sd_bus *, const char *, const char *, const char *, sd_bus_message *reply,
		  void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		return sd_bus_message_append(reply, "b", static_cast<int>(mgr(userdata).capturing()));
	});
}

int get_pending(sd_bus *, const char *, const char *, const char *, sd_bus_message *reply,
		void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		return sd_bus_message_append(reply, "b", static_cast<int>(mgr(userdata).pending()));
	});
}

const sd_bus_vtable calibration_vtable[] = {
	SD_BUS_VTABLE_START(0),
	SD_BUS_METHOD_WITH_ARGS("Capture", SD_BUS_ARGS("s", position, "u", samples),
				SD_BUS_RESULT("a{sv}", result), method_capture, SD_BUS_VTABLE_UNPRIVILEGED),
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
	SD_BUS_PROPERTY("Captures", "a(sudd)", get_captures, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Capturing", "b", get_capturing, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Pending", "b", get_pending, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_SIGNAL_WITH_ARGS("CaptureProgress", SD_BUS_ARGS("s", position, "u", done, "u", total), 0),
	SD_BUS_VTABLE_END,
};

} // namespace

int build_capture_result(sd_bus_message *m, const std::string &position,
			 const tilt::capture_result &r, double noise_mg)
{
	int ret = sd_bus_message_open_container(m, 'a', "{sv}");
	if (ret >= 0)
		ret = append_dict_string(m, "Position", position);
	if (ret >= 0)
		ret = append_dict_uint(m, "Samples", static_cast<std::uint32_t>(r.samples));
	if (ret >= 0)
		ret = append_dict_double(m, "Temperature", r.temperature.value());
	if (ret >= 0)
		ret = append_dict_double(m, "AccelX", r.mean[0].value());
	if (ret >= 0)
		ret = append_dict_double(m, "AccelY", r.mean[1].value());
	if (ret >= 0)
		ret = append_dict_double(m, "AccelZ", r.mean[2].value());
	if (ret >= 0)
		ret = append_dict_double(m, "NoiseRms", noise_mg);
	if (ret >= 0)
		ret = sd_bus_message_close_container(m);
	return ret;
}

void add_calibration_object(manager &m, std::vector<slot_ptr> &slots)
{
	sd_bus_slot *slot = nullptr;
	const int r = sd_bus_add_object_vtable(m.bus(), &slot, object_path, calibration_interface,
					       calibration_vtable, &m);
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), "Failed to add org.tiltd.Tilt1.Calibration");
	slots.emplace_back(slot);
}

} // namespace tiltd
