// SPDX-License-Identifier: MIT
// org.tiltd.Tilt1: the reading properties and GetSnapshot. Properties answer with
// the values last published (what PropertiesChanged announced, within the
// deadband of the live reading); GetSnapshot answers with the live reading.
#include "bus.hpp"

#include "manager.hpp"

namespace tiltd {

namespace {

manager &mgr(void *userdata) { return *static_cast<manager *>(userdata); }

int get_double(sd_bus_message *reply, double v) { return sd_bus_message_append(reply, "d", v); }

#define TILTD_GETTER(fn, expr)                                                                     \
	int fn(sd_bus *, const char *, const char *, const char *, sd_bus_message *reply,          \
	       void *userdata, sd_bus_error *error)                                                \
	{                                                                                          \
		return bus_guard(error, [&] {                                                      \
			const manager &m = mgr(userdata);                                          \
			return (expr);                                                             \
		});                                                                                \
	}

TILTD_GETTER(get_pitch, get_double(reply, m.published().pitch))
TILTD_GETTER(get_roll, get_double(reply, m.published().roll))
TILTD_GETTER(get_accuracy, get_double(reply, m.published().accuracy))
TILTD_GETTER(get_temperature, get_double(reply, m.published().temperature))
TILTD_GETTER(get_yaw_rate, get_double(reply, m.published().yaw_rate))
TILTD_GETTER(get_stationary, sd_bus_message_append(reply, "b", static_cast<int>(m.published().stationary)))
TILTD_GETTER(get_calibration_state, sd_bus_message_append(reply, "s", m.calibration_state().c_str()))
TILTD_GETTER(get_sample_rate, get_double(reply, m.sample_rate()))
TILTD_GETTER(get_averaging, sd_bus_message_append(reply, "u", m.published().averaging))
TILTD_GETTER(get_sensor_state, sd_bus_message_append(reply, "s", m.sensor_state().c_str()))
TILTD_GETTER(get_timestamp, sd_bus_message_append(reply, "t", m.published().timestamp))
TILTD_GETTER(get_sensor, sd_bus_message_append(reply, "s", m.sensor_description().c_str()))

#undef TILTD_GETTER

int method_get_snapshot(sd_bus_message *msg, void *userdata, sd_bus_error *error)
{
	return bus_guard(error, [&] {
		const manager &m = mgr(userdata);
		const reading_values v = m.live();
		sd_bus_message *r = nullptr;
		int ret = sd_bus_message_new_method_return(msg, &r);
		if (ret < 0)
			return ret;
		message_ptr reply(r);
		if ((ret = sd_bus_message_open_container(r, 'a', "{sv}")) < 0 ||
		    (ret = append_dict_double(r, "Pitch", v.pitch)) < 0 ||
		    (ret = append_dict_double(r, "Roll", v.roll)) < 0 ||
		    (ret = append_dict_double(r, "Accuracy", v.accuracy)) < 0 ||
		    (ret = append_dict_double(r, "Temperature", v.temperature)) < 0 ||
		    (ret = append_dict_double(r, "YawRate", v.yaw_rate)) < 0 ||
		    (ret = append_dict_bool(r, "Stationary", v.stationary)) < 0 ||
		    (ret = append_dict_string(r, "CalibrationState", m.calibration_state())) < 0 ||
		    (ret = append_dict_double(r, "SampleRate", m.sample_rate())) < 0 ||
		    (ret = append_dict_uint(r, "Averaging", v.averaging)) < 0 ||
		    (ret = append_dict_string(r, "SensorState", m.sensor_state())) < 0 ||
		    (ret = append_dict_uint64(r, "Timestamp", v.timestamp)) < 0 ||
		    (ret = append_dict_string(r, "Sensor", m.sensor_description())) < 0 ||
		    (ret = sd_bus_message_close_container(r)) < 0)
			return ret;
		return sd_bus_send(nullptr, r, nullptr);
	});
}

const sd_bus_vtable tilt_vtable[] = {
	SD_BUS_VTABLE_START(0),
	SD_BUS_PROPERTY("Pitch", "d", get_pitch, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Roll", "d", get_roll, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Accuracy", "d", get_accuracy, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Temperature", "d", get_temperature, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("YawRate", "d", get_yaw_rate, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Stationary", "b", get_stationary, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("CalibrationState", "s", get_calibration_state, 0,
			SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("SampleRate", "d", get_sample_rate, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Averaging", "u", get_averaging, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("SensorState", "s", get_sensor_state, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Timestamp", "t", get_timestamp, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_PROPERTY("Sensor", "s", get_sensor, 0, SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE),
	SD_BUS_METHOD_WITH_ARGS("GetSnapshot", SD_BUS_NO_ARGS, SD_BUS_RESULT("a{sv}", snapshot),
				method_get_snapshot, SD_BUS_VTABLE_UNPRIVILEGED),
	SD_BUS_VTABLE_END,
};

template <class T>
int append_entry(sd_bus_message *m, const char *key, const char *sig, T v)
{
	int r = sd_bus_message_open_container(m, 'e', "sv");
	if (r >= 0)
		r = sd_bus_message_append(m, "s", key);
	if (r >= 0)
		r = sd_bus_message_open_container(m, 'v', sig);
	if (r >= 0)
		r = sd_bus_message_append(m, sig, v);
	if (r >= 0)
		r = sd_bus_message_close_container(m);
	if (r >= 0)
		r = sd_bus_message_close_container(m);
	return r;
}

} // namespace

int append_dict_double(sd_bus_message *m, const char *key, double v) { return append_entry(m, key, "d", v); }
int append_dict_uint(sd_bus_message *m, const char *key, std::uint32_t v) { return append_entry(m, key, "u", v); }
int append_dict_uint64(sd_bus_message *m, const char *key, std::uint64_t v) { return append_entry(m, key, "t", v); }
int append_dict_bool(sd_bus_message *m, const char *key, bool v) { return append_entry(m, key, "b", static_cast<int>(v)); }
int append_dict_string(sd_bus_message *m, const char *key, const std::string &v)
{
	return append_entry(m, key, "s", v.c_str());
}

namespace {

int append_main_property(sd_bus_message *msg, const manager &m, std::uint32_t bit)
{
	const reading_values &v = m.published();
	switch (bit) {
	case prop_pitch:
		return append_dict_double(msg, "Pitch", v.pitch);
	case prop_roll:
		return append_dict_double(msg, "Roll", v.roll);
	case prop_accuracy:
		return append_dict_double(msg, "Accuracy", v.accuracy);
	case prop_temperature:
		return append_dict_double(msg, "Temperature", v.temperature);
	case prop_yaw_rate:
		return append_dict_double(msg, "YawRate", v.yaw_rate);
	case prop_stationary:
		return append_dict_bool(msg, "Stationary", v.stationary);
	case prop_calibration_state:
		return append_dict_string(msg, "CalibrationState", m.calibration_state());
	case prop_sample_rate:
		return append_dict_double(msg, "SampleRate", m.sample_rate());
	case prop_averaging:
		return append_dict_uint(msg, "Averaging", v.averaging);
	case prop_sensor_state:
		return append_dict_string(msg, "SensorState", m.sensor_state());
	case prop_timestamp:
		return append_dict_uint64(msg, "Timestamp", v.timestamp);
	case prop_sensor:
		return append_dict_string(msg, "Sensor", m.sensor_description());
	default:
		return 0;
	}
}

} // namespace

int emit_main_properties_changed(const manager &m, std::uint32_t props)
{
	props &= main_interface_props;
	if (props == 0)
		return 0;
	sd_bus_message *raw = nullptr;
	int r = sd_bus_message_new_signal(m.bus(), &raw, object_path,
					  "org.freedesktop.DBus.Properties", "PropertiesChanged");
	if (r < 0)
		return r;
	message_ptr msg(raw);
	if ((r = sd_bus_message_append_basic(raw, 's', main_interface)) < 0 ||
	    (r = sd_bus_message_open_container(raw, 'a', "{sv}")) < 0)
		return r;
	// The bits in the order of property_names(): the vtable's order.
	for (std::uint32_t bit = prop_pitch; bit <= prop_sensor; bit <<= 1)
		if ((props & bit) && (r = append_main_property(raw, m, bit)) < 0)
			return r;
	if ((r = sd_bus_message_close_container(raw)) < 0 ||
	    (r = sd_bus_message_open_container(raw, 'a', "s")) < 0 ||
	    (r = sd_bus_message_close_container(raw)) < 0)
		return r;
	return sd_bus_send(m.bus(), raw, nullptr);
}

void add_bus_objects(manager &m, std::vector<slot_ptr> &slots)
{
	sd_bus_slot *slot = nullptr;
	const int r = sd_bus_add_object_vtable(m.bus(), &slot, object_path, main_interface, tilt_vtable, &m);
	if (r < 0)
		throw std::system_error(-r, std::generic_category(), "Failed to add org.tiltd.Tilt1");
	slots.emplace_back(slot);
	add_calibration_object(m, slots);
}

} // namespace tiltd
