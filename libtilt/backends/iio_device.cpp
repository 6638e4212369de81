// SPDX-License-Identifier: MIT
#include "iio_device.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"
#include "tilt/mount.hpp"

namespace tilt {

unsigned iio_channel_map::accel_axes() const
{
	return accel[2] >= 0 ? 3u : (usable() ? 2u : 0u);
}

namespace {

bool is_indexed(std::string_view id, std::string_view prefix)
{
	// "temp", "temp0", "temp1" are all a temperature; "temperature" is not.
	if (id.substr(0, prefix.size()) != prefix)
		return false;
	for (char c : id.substr(prefix.size()))
		if (c < '0' || c > '9')
			return false;
	return true;
}

} // namespace

iio_channel_map match_iio_channels(const std::vector<iio_channel_desc> &channels)
{
	iio_channel_map m;
	for (std::size_t i = 0; i < channels.size(); ++i) {
		const auto &c = channels[i];
		if (!c.input || !c.scan_element)
			continue;
		const int idx = static_cast<int>(i);
		auto take = [&](int &slot) {
			if (slot < 0)
				slot = idx;
		};
		if (c.id == "accel_x")
			take(m.accel[0]);
		else if (c.id == "accel_y")
			take(m.accel[1]);
		else if (c.id == "accel_z")
			take(m.accel[2]);
		else if (c.id == "anglvel_z")
			take(m.anglvel_z);
		else if (is_indexed(c.id, "temp"))
			take(m.temp);
		else if (c.id == "timestamp")
			take(m.timestamp);
	}
	return m;
}

bool iio_device_matches(std::string_view selector, std::string_view name, std::string_view label,
			std::string_view id)
{
	return !selector.empty() && (selector == name || selector == label || selector == id);
}

matrix3 iio_mount_matrix(std::string_view attribute_text)
{
	std::string_view t = attribute_text;
	while (!t.empty() && (t.back() == '\n' || t.back() == ' ' || t.back() == '\0'))
		t.remove_suffix(1);
	if (t.empty())
		return identity3;
	try {
		return parse_mount_matrix(t);
	} catch (const error &e) {
		throw backend_error(std::string("the device's mount matrix is unusable: ") + e.what());
	}
}

namespace iio_detail {

namespace {

std::string text_or_empty(const char *s) { return s ? s : ""; }

std::string chan_id(const iio_channel *c) { return text_or_empty(iio().iio_channel_get_id(c)); }

std::vector<iio_channel_desc> describe_channels(const iio_device *dev)
{
	std::vector<iio_channel_desc> out;
	const unsigned n = iio().iio_device_get_channels_count(dev);
	out.reserve(n);
	for (unsigned i = 0; i < n; ++i) {
		const iio_channel *c = iio().iio_device_get_channel(dev, i);
		out.push_back({chan_id(c), !iio().iio_channel_is_output(c), iio().iio_channel_is_scan_element(c)});
	}
	return out;
}

double read_channel_attr(const iio_channel *c, const char *attr, double fallback)
{
	if (!iio().iio_channel_find_attr(c, attr))
		return fallback;
	double v = 0.0;
	if (iio().iio_channel_attr_read_double(c, attr, &v) < 0 || !std::isfinite(v))
		return fallback;
	return v;
}

std::string read_device_attr(const iio_device *dev, const char *attr)
{
	if (!iio().iio_device_find_attr(dev, attr))
		return {};
	char buf[256];
	const ssize_t n = iio().iio_device_attr_read(dev, attr, buf, sizeof(buf));
	if (n <= 0)
		return {};
	std::string s(buf, strnlen(buf, sizeof(buf)));
	while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
		s.pop_back();
	return s;
}

// The IIO core names a driver's own trigger "<name>-dev<N>" for iio:deviceN.
std::string own_trigger_name(std::string_view name, std::string_view id)
{
	const auto digits = id.find_first_of("0123456789");
	return std::string(name) + "-dev" +
	       std::string(digits == std::string_view::npos ? std::string_view{} : id.substr(digits));
}

iio_scan_type scan_type_of(const iio_data_format &f)
{
	iio_scan_type t;
	t.storage_bits = f.length;
	t.real_bits = f.bits;
	t.shift = f.shift;
	t.is_signed = f.is_signed;
	t.big_endian = f.is_be;
	t.repeat = f.repeat;
	return t;
}

} // namespace

device_names names_of(const iio_device *dev)
{
	return {text_or_empty(iio().iio_device_get_name(dev)), text_or_empty(iio().iio_device_get_id(dev)),
		text_or_empty(iio().iio_device_get_label(dev))};
}

iio_device *find_device(iio_context *ctx, const std::string &selector)
{
	const unsigned n = iio().iio_context_get_devices_count(ctx);
	for (unsigned i = 0; i < n; ++i) {
		iio_device *d = iio().iio_context_get_device(ctx, i);
		if (iio().iio_device_is_trigger(d))
			continue;
		if (!selector.empty()) {
			const auto names = names_of(d);
			if (iio_device_matches(selector, names.name, names.label, names.id))
				return d;
			continue;
		}
		if (match_iio_channels(describe_channels(d)).usable())
			return d;
	}
	return nullptr;
}

void lanes::place(iio_buffer *buf)
{
	const auto *start = static_cast<const char *>(iio().iio_buffer_start(buf));
	each([&](lane &l) {
		if (l.present())
			l.offset = static_cast<const char *>(iio().iio_buffer_first(buf, l.chn)) - start;
	});
}

sample lanes::decode(const char *p) const
{
	sample s;
	s.accel_axes = accel[2].present() ? 3u : 2u;
	for (std::size_t a = 0; a < 3; ++a)
		if (accel[a].present())
			s.accel[a] = iio_accel_to_g(static_cast<double>(accel[a].decode(p)), accel[a].scaling);
	if (anglvel.present())
		s.yaw_rate = iio_anglvel_to_dps(static_cast<double>(anglvel.decode(p)), anglvel.scaling);
	if (temp.present())
		s.temperature = iio_temp_to_celsius(static_cast<double>(temp.decode(p)), temp.scaling);
	if (timestamp.present())
		s.time = std::chrono::nanoseconds(timestamp.decode(p));
	return s;
}

lanes bind_lanes(iio_device *dev, const device_names &names)
{
	const auto map = match_iio_channels(describe_channels(dev));
	if (!map.usable())
		throw backend_error("IIO device '" + names.shown() +
				    "' has no buffered accel x/y channels: not an accelerometer");

	const unsigned nch = iio().iio_device_get_channels_count(dev);
	for (unsigned i = 0; i < nch; ++i)
		iio().iio_channel_disable(iio().iio_device_get_channel(dev, i));

	lanes out;
	auto bind = [&](lane &l, int index, bool scaled) {
		if (index < 0)
			return;
		l.chn = iio().iio_device_get_channel(dev, static_cast<unsigned>(index));
		l.type = scan_type_of(*iio().iio_channel_get_data_format(l.chn));
		check_scan_type(l.type, chan_id(l.chn));
		if (scaled)
			l.scaling = {read_channel_attr(l.chn, "scale", 1.0),
				     read_channel_attr(l.chn, "offset", 0.0)};
		iio().iio_channel_enable(l.chn);
	};
	for (std::size_t a = 0; a < 3; ++a)
		bind(out.accel[a], map.accel[a], true);
	bind(out.anglvel, map.anglvel_z, true);
	bind(out.temp, map.temp, true);
	bind(out.timestamp, map.timestamp, false);
	out.accel_axes = map.accel_axes();
	return out;
}

matrix3 read_mount_matrix(const iio_device *dev, const iio_channel *accel_x)
{
	// The ABI puts the matrix on the channel type (in_accel_mount_matrix), which
	// libiio shows as a channel attribute of every accel channel; some drivers
	// have one for the whole device.
	std::string mm;
	char text[256] = {};
	if (iio().iio_channel_find_attr(accel_x, "mount_matrix") &&
	    iio().iio_channel_attr_read(accel_x, "mount_matrix", text, sizeof(text)) > 0)
		mm.assign(text, strnlen(text, sizeof(text)));
	for (const char *attr : {"in_accel_mount_matrix", "in_mount_matrix", "mount_matrix"})
		if (mm.empty())
			mm = read_device_attr(dev, attr);
	return iio_mount_matrix(mm);
}

void select_own_trigger(iio_context *ctx, iio_device *dev, const device_names &names)
{
	const std::string own = own_trigger_name(names.name, names.id);
	const unsigned ndev = iio().iio_context_get_devices_count(ctx);
	for (unsigned i = 0; i < ndev; ++i) {
		const iio_device *t = iio().iio_context_get_device(ctx, i);
		const char *tname = iio().iio_device_get_name(t);
		if (iio().iio_device_is_trigger(t) && tname && own == tname) {
			const int ret = iio().iio_device_set_trigger(dev, t);
			if (ret < 0 && ret != -EBUSY)
				throw backend_error("cannot set trigger " + own + " on " + names.id + ": " +
						    errno_text(ret));
			return;
		}
	}
}

double apply_sample_rate(iio_device *dev, const device_names &names, double rate_hz)
{
	const bool has = iio().iio_device_find_attr(dev, "sampling_frequency") != nullptr;
	if (rate_hz > 0.0 && has) {
		const int ret = iio().iio_device_attr_write_double(dev, "sampling_frequency", rate_hz);
		if (ret < 0)
			throw backend_error("IIO device " + names.id + " refuses sampling_frequency " +
					    std::to_string(rate_hz) + " Hz: " + errno_text(ret) +
					    " (see sampling_frequency_available)");
	}
	double rate = 0.0;
	if (has && iio().iio_device_attr_read_double(dev, "sampling_frequency", &rate) < 0)
		rate = 0.0;
	return std::isfinite(rate) && rate > 0.0 ? rate : 0.0;
}

sensor_info describe_sensor(const iio_device *dev, const device_names &names, const std::string &uri,
			    const lanes &l, double rate_hz)
{
	sensor_info info;
	info.model = names.shown();
	// The IIO ABI's device attribute (Documentation/ABI/testing/sysfs-bus-iio,
	// "serialnumber"), which the driver reads from SERIAL_NUM at probe.
	info.serial = read_device_attr(dev, "serialnumber");
	info.description = uri + " " + names.id + (names.label.empty() ? "" : " (" + names.label + ")");
	info.accel_axes = l.accel_axes;
	info.has_gyro = l.anglvel.present();
	info.has_temperature = l.temp.present();
	info.sample_rate_hz = rate_hz;
	return info;
}

std::size_t batch_size(std::size_t option, double rate_hz)
{
	if (option > 0)
		return option;
	return rate_hz > 0.0 ? std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(rate_hz / 20.0)))
			     : 16;
}

std::chrono::microseconds batch_duration(std::size_t batch, double rate_hz)
{
	if (!(rate_hz > 0.0))
		return {};
	return std::chrono::microseconds(
		static_cast<std::int64_t>(std::llround(static_cast<double>(batch) * 1e6 / rate_hz)));
}

bool lost_device_error(ssize_t err)
{
	switch (-err) {
	case ENODEV:
	case EBADF:
	case ENXIO:
	case EIO:
	case EPIPE:
	case ECONNRESET:
	case ESHUTDOWN:
	case ENOENT:
	case ETIMEDOUT:
		return true;
	default:
		return false;
	}
}

} // namespace iio_detail

} // namespace tilt
