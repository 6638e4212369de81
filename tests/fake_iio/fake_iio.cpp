// SPDX-License-Identifier: MIT
// The libiio functions the backend resolves (see libtilt/backends/iio_library.hpp),
// over an in-memory context. Only what the backend relies on is modelled.
#include "fake_iio.hpp"

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include <sys/eventfd.h>
#include <unistd.h>

struct iio_channel {
	fake_iio::channel_spec spec;
	bool enabled = false;
};

struct iio_device {
	fake_iio::device_spec spec;
	std::vector<std::unique_ptr<iio_channel>> channels;
	mutable std::map<std::string, std::string> attrs;
	iio_context *ctx = nullptr;
};

struct iio_context {
	std::vector<std::unique_ptr<iio_device>> devices;
	bool pollable = true;
};

struct iio_buffer {
	const iio_device *dev = nullptr;
	std::size_t samples = 0;
	std::vector<char> data; // the last refill
	bool blocking = true;
	bool pollable = true;
	int poll_fd = -1;
	std::map<const iio_channel *, std::size_t> offsets;
	std::size_t step = 0;
};

namespace {

struct refill_item {
	std::vector<unsigned char> bytes;
	int error = 0;
};

struct world {
	std::mutex m;
	std::condition_variable cv;
	bool installed = false;
	fake_iio::context_spec spec;
	std::deque<refill_item> queue;
	bool cancelled = false;
	int create_buffer_errno = 0;
	fake_iio::counters stats;
	iio_buffer *open_buffer = nullptr;
	iio_device *selected = nullptr; // the device a buffer was made for, or enabled on
};

world &w()
{
	static world instance;
	return instance;
}

const std::string *find(const std::map<std::string, std::string> &m, const char *key)
{
	const auto it = m.find(key);
	return it == m.end() ? nullptr : &it->second;
}

ssize_t copy_attr(const std::string *v, char *dst, std::size_t len)
{
	if (!v)
		return -ENOENT;
	if (len == 0)
		return -EINVAL;
	const std::size_t n = std::min(v->size(), len - 1);
	std::memcpy(dst, v->data(), n);
	dst[n] = '\0';
	return static_cast<ssize_t>(n + 1);
}

int parse_double(const std::string *v, double *out)
{
	if (!v)
		return -ENOENT;
	char *end = nullptr;
	const double d = std::strtod(v->c_str(), &end);
	if (end == v->c_str())
		return -EINVAL;
	*out = d;
	return 0;
}

void layout(iio_buffer &b)
{
	std::size_t off = 0, widest = 1;
	b.offsets.clear();
	for (const auto &c : b.dev->channels) {
		if (!c->enabled)
			continue;
		const std::size_t size = c->spec.format.length / 8 * c->spec.format.repeat;
		const std::size_t align = c->spec.format.length / 8;
		off = (off + align - 1) / align * align;
		b.offsets[c.get()] = off;
		off += size;
		widest = std::max(widest, align);
	}
	b.step = (off + widest - 1) / widest * widest;
}

} // namespace

namespace fake_iio {

iio_data_format scan_format(bool big_endian, bool is_signed, unsigned bits, unsigned storage,
			    unsigned shift)
{
	iio_data_format f{};
	f.length = storage;
	f.bits = bits;
	f.shift = shift;
	f.is_signed = is_signed;
	f.is_fully_defined = bits == storage;
	f.is_be = big_endian;
	f.with_scale = false;
	f.scale = 1.0;
	f.repeat = 1;
	return f;
}

void install(const context_spec &spec)
{
	auto &x = w();
	std::lock_guard<std::mutex> l(x.m);
	x.installed = true;
	x.spec = spec;
	x.queue.clear();
	x.cancelled = false;
	x.create_buffer_errno = 0;
	const int contexts = x.stats.contexts_alive, buffers = x.stats.buffers_alive;
	x.stats = {};
	x.stats.contexts_alive = contexts;
	x.stats.buffers_alive = buffers;
}

void uninstall()
{
	auto &x = w();
	std::lock_guard<std::mutex> l(x.m);
	x.installed = false;
}

void queue_refill(const std::vector<unsigned char> &bytes)
{
	auto &x = w();
	{
		std::lock_guard<std::mutex> l(x.m);
		x.queue.push_back({bytes, 0});
	}
	x.cv.notify_all();
}

void queue_refill_error(int negative_errno)
{
	auto &x = w();
	{
		std::lock_guard<std::mutex> l(x.m);
		x.queue.push_back({{}, negative_errno});
	}
	x.cv.notify_all();
}

void fail_create_buffer(int err)
{
	std::lock_guard<std::mutex> l(w().m);
	w().create_buffer_errno = err;
}

std::size_t offset_of(const std::string &channel_id)
{
	std::lock_guard<std::mutex> l(w().m);
	const iio_buffer *b = w().open_buffer;
	if (!b)
		return 0;
	for (const auto &[c, off] : b->offsets)
		if (c->spec.id == channel_id)
			return off;
	return 0;
}

std::size_t sample_size()
{
	std::lock_guard<std::mutex> l(w().m);
	return w().open_buffer ? w().open_buffer->step : 0;
}

counters stats()
{
	std::lock_guard<std::mutex> l(w().m);
	counters c = w().stats;
	c.enabled.clear();
	if (w().selected)
		for (const auto &ch : w().selected->channels)
			if (ch->enabled)
				c.enabled.push_back(ch->spec.id);
	return c;
}

std::string device_attr(const std::string &device_id, const std::string &attr)
{
	std::lock_guard<std::mutex> l(w().m);
	if (!w().selected || w().selected->spec.id != device_id)
		return {};
	const auto *v = find(w().selected->attrs, attr.c_str());
	return v ? *v : std::string();
}

} // namespace fake_iio

// ---------------------------------------------------------------- the libiio API

iio_context *iio_create_context_from_uri(const char *uri)
{
	auto &x = w();
	std::lock_guard<std::mutex> l(x.m);
	if (!x.installed) {
		errno = ENODEV;
		return nullptr;
	}
	if (x.spec.uri != uri) {
		errno = ENOENT;
		return nullptr;
	}
	auto ctx = std::make_unique<iio_context>();
	ctx->pollable = x.spec.pollable;
	for (const auto &d : x.spec.devices) {
		auto dev = std::make_unique<iio_device>();
		dev->spec = d;
		dev->attrs = d.attrs;
		dev->ctx = ctx.get();
		for (const auto &c : d.channels)
			dev->channels.push_back(std::make_unique<iio_channel>(iio_channel{c, false}));
		ctx->devices.push_back(std::move(dev));
	}
	++x.stats.contexts_alive;
	return ctx.release();
}

void iio_context_destroy(iio_context *ctx)
{
	auto &x = w();
	std::lock_guard<std::mutex> l(x.m);
	for (const auto &d : ctx->devices)
		if (x.selected == d.get())
			x.selected = nullptr;
	--x.stats.contexts_alive;
	delete ctx;
}

unsigned int iio_context_get_devices_count(const iio_context *ctx)
{
	return static_cast<unsigned>(ctx->devices.size());
}

iio_device *iio_context_get_device(const iio_context *ctx, unsigned int index)
{
	return index < ctx->devices.size() ? ctx->devices[index].get() : nullptr;
}

const char *iio_device_get_id(const iio_device *dev) { return dev->spec.id.c_str(); }
const char *iio_device_get_name(const iio_device *dev)
{
	return dev->spec.name.empty() ? nullptr : dev->spec.name.c_str();
}
const char *iio_device_get_label(const iio_device *dev)
{
	return dev->spec.label.empty() ? nullptr : dev->spec.label.c_str();
}
bool iio_device_is_trigger(const iio_device *dev) { return dev->spec.trigger; }

unsigned int iio_device_get_channels_count(const iio_device *dev)
{
	return static_cast<unsigned>(dev->channels.size());
}

iio_channel *iio_device_get_channel(const iio_device *dev, unsigned int index)
{
	return index < dev->channels.size() ? dev->channels[index].get() : nullptr;
}

const char *iio_device_find_attr(const iio_device *dev, const char *name)
{
	std::lock_guard<std::mutex> l(w().m);
	const auto it = dev->attrs.find(name);
	return it == dev->attrs.end() ? nullptr : it->first.c_str();
}

ssize_t iio_device_attr_read(const iio_device *dev, const char *attr, char *dst, size_t len)
{
	std::lock_guard<std::mutex> l(w().m);
	return copy_attr(find(dev->attrs, attr), dst, len);
}

int iio_device_attr_read_double(const iio_device *dev, const char *attr, double *val)
{
	std::lock_guard<std::mutex> l(w().m);
	return parse_double(find(dev->attrs, attr), val);
}

int iio_device_attr_write_double(const iio_device *dev, const char *attr, double val)
{
	std::lock_guard<std::mutex> l(w().m);
	auto it = dev->attrs.find(attr);
	if (it == dev->attrs.end())
		return -ENOENT;
	// A device that only runs at the rates it lists, as real drivers do.
	const auto *avail = find(dev->attrs, "sampling_frequency_available");
	const std::string text = std::to_string(static_cast<long long>(val));
	if (avail && (" " + *avail + " ").find(" " + text + " ") == std::string::npos)
		return -EINVAL;
	it->second = text;
	return 0;
}

int iio_device_set_trigger(const iio_device *dev, const iio_device *trigger)
{
	(void)dev;
	std::lock_guard<std::mutex> l(w().m);
	w().stats.trigger = trigger ? trigger->spec.name : "";
	return 0;
}

const char *iio_channel_get_id(const iio_channel *chn) { return chn->spec.id.c_str(); }
bool iio_channel_is_output(const iio_channel *chn) { return chn->spec.output; }
bool iio_channel_is_scan_element(const iio_channel *chn) { return chn->spec.scan_element; }
const iio_data_format *iio_channel_get_data_format(const iio_channel *chn) { return &chn->spec.format; }

void iio_channel_enable(iio_channel *chn)
{
	std::lock_guard<std::mutex> l(w().m);
	chn->enabled = true;
}

void iio_channel_disable(iio_channel *chn)
{
	std::lock_guard<std::mutex> l(w().m);
	chn->enabled = false;
}

const char *iio_channel_find_attr(const iio_channel *chn, const char *name)
{
	const auto it = chn->spec.attrs.find(name);
	return it == chn->spec.attrs.end() ? nullptr : it->first.c_str();
}

ssize_t iio_channel_attr_read(const iio_channel *chn, const char *attr, char *dst, size_t len)
{
	return copy_attr(find(chn->spec.attrs, attr), dst, len);
}

int iio_channel_attr_read_double(const iio_channel *chn, const char *attr, double *val)
{
	return parse_double(find(chn->spec.attrs, attr), val);
}

iio_buffer *iio_device_create_buffer(const iio_device *dev, size_t samples_count, bool cyclic)
{
	auto &x = w();
	std::lock_guard<std::mutex> l(x.m);
	if (x.create_buffer_errno || cyclic || samples_count == 0) {
		errno = x.create_buffer_errno ? x.create_buffer_errno : EINVAL;
		return nullptr;
	}
	auto b = std::make_unique<iio_buffer>();
	b->dev = dev;
	b->samples = samples_count;
	b->pollable = dev->ctx->pollable;
	if (b->pollable)
		b->poll_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
	layout(*b);
	x.selected = const_cast<iio_device *>(dev);
	x.open_buffer = b.get();
	x.cancelled = false;
	x.stats.buffer_samples = samples_count;
	x.stats.blocking = true;
	++x.stats.buffers_alive;
	return b.release();
}

void iio_buffer_destroy(iio_buffer *buf)
{
	auto &x = w();
	std::lock_guard<std::mutex> l(x.m);
	if (buf->poll_fd >= 0)
		::close(buf->poll_fd);
	if (x.open_buffer == buf)
		x.open_buffer = nullptr;
	--x.stats.buffers_alive;
	delete buf;
}

int iio_buffer_set_blocking_mode(iio_buffer *buf, bool blocking)
{
	std::lock_guard<std::mutex> l(w().m);
	if (!buf->pollable)
		return -ENOSYS;
	buf->blocking = blocking;
	w().stats.blocking = blocking;
	return 0;
}

int iio_buffer_get_poll_fd(iio_buffer *buf) { return buf->pollable ? buf->poll_fd : -ENOSYS; }

ssize_t iio_buffer_refill(iio_buffer *buf)
{
	auto &x = w();
	std::unique_lock<std::mutex> l(x.m);
	if (buf->blocking) {
		x.stats.waiting = true;
		x.cv.wait(l, [&] { return !x.queue.empty() || x.cancelled; });
		x.stats.waiting = false;
	}
	if (x.cancelled)
		return -EBADF;
	if (x.queue.empty())
		return -EAGAIN;
	refill_item item = std::move(x.queue.front());
	x.queue.pop_front();
	++x.stats.refills;
	if (item.error)
		return item.error;
	buf->data.assign(item.bytes.begin(), item.bytes.end());
	return static_cast<ssize_t>(buf->data.size());
}

void iio_buffer_cancel(iio_buffer *buf)
{
	(void)buf;
	auto &x = w();
	{
		std::lock_guard<std::mutex> l(x.m);
		x.cancelled = true;
		++x.stats.cancels;
	}
	x.cv.notify_all();
}

void *iio_buffer_start(const iio_buffer *buf) { return const_cast<char *>(buf->data.data()); }

void *iio_buffer_end(const iio_buffer *buf)
{
	return const_cast<char *>(buf->data.data() + buf->data.size());
}

ptrdiff_t iio_buffer_step(const iio_buffer *buf) { return static_cast<ptrdiff_t>(buf->step); }

void *iio_buffer_first(const iio_buffer *buf, const iio_channel *chn)
{
	const auto it = buf->offsets.find(chn);
	const std::size_t off = it == buf->offsets.end() ? 0 : it->second;
	return const_cast<char *>(buf->data.data() + off);
}
