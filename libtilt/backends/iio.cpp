// SPDX-License-Identifier: MIT
// libiio 0.24 backend. libiio hands over raw scan elements: it converts endianness,
// sign and shift (iio_channel_convert) but applies neither scale nor offset, so that
// is done here, once per sample, from values read when the device is opened.
#include "tilt/iio_backend.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>

#include <dlfcn.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <iio.h>

#include "tilt/error.hpp"
#include "tilt/mount.hpp"

namespace tilt {

namespace {

// libiio is opened with dlopen when the first IIO backend is made, not linked:
// its dependency tree (libxml2 and ICU, libusb, avahi, libdbus) costs about
// 1.4 MB of resident memory that runs on the dummy or replay backend never use.
// iio.h still gives the types and, through decltype, each function's exact type.
#define TILT_IIO_FUNCTIONS(X) \
	X(iio_buffer_cancel) \
	X(iio_buffer_destroy) \
	X(iio_buffer_end) \
	X(iio_buffer_first) \
	X(iio_buffer_get_poll_fd) \
	X(iio_buffer_refill) \
	X(iio_buffer_set_blocking_mode) \
	X(iio_buffer_start) \
	X(iio_buffer_step) \
	X(iio_channel_attr_read) \
	X(iio_channel_attr_read_double) \
	X(iio_channel_convert) \
	X(iio_channel_disable) \
	X(iio_channel_enable) \
	X(iio_channel_find_attr) \
	X(iio_channel_get_data_format) \
	X(iio_channel_get_id) \
	X(iio_channel_is_output) \
	X(iio_channel_is_scan_element) \
	X(iio_context_destroy) \
	X(iio_context_get_device) \
	X(iio_context_get_devices_count) \
	X(iio_create_context_from_uri) \
	X(iio_device_attr_read) \
	X(iio_device_attr_read_double) \
	X(iio_device_attr_write_double) \
	X(iio_device_create_buffer) \
	X(iio_device_find_attr) \
	X(iio_device_get_channel) \
	X(iio_device_get_channels_count) \
	X(iio_device_get_id) \
	X(iio_device_get_label) \
	X(iio_device_get_name) \
	X(iio_device_is_trigger) \
	X(iio_device_set_trigger) \
	X(iio_strerror)

struct iio_api {
#define TILT_IIO_MEMBER(name) decltype(&::name) name = nullptr;
	TILT_IIO_FUNCTIONS(TILT_IIO_MEMBER)
#undef TILT_IIO_MEMBER
};

// The dlopen handle, closed with the process (a function-local static).
class iio_library {
public:
	iio_library()
	{
		// The soname of libiio 0.x: the runtime package provides it, -dev not needed.
		handle_ = ::dlopen("libiio.so.0", RTLD_NOW | RTLD_LOCAL);
		if (!handle_) {
			const char *e = ::dlerror();
			error_ = e ? e : "dlopen failed";
			return;
		}
#define TILT_IIO_RESOLVE(name) resolve(api_.name, #name);
		TILT_IIO_FUNCTIONS(TILT_IIO_RESOLVE)
#undef TILT_IIO_RESOLVE
		if (!error_.empty()) {
			::dlclose(handle_);
			handle_ = nullptr;
		}
	}
	~iio_library()
	{
		if (handle_)
			::dlclose(handle_);
	}
	iio_library(const iio_library &) = delete;
	iio_library &operator=(const iio_library &) = delete;

	[[nodiscard]] const iio_api *api() const { return handle_ ? &api_ : nullptr; }
	[[nodiscard]] const std::string &error() const { return error_; }

private:
	template <class F>
	void resolve(F &fn, const char *name)
	{
		// POSIX guarantees a data pointer from dlsym converts to a function pointer.
		void *sym = ::dlsym(handle_, name);
		if (!sym) {
			if (error_.empty())
				error_ = std::string("libiio.so.0 has no ") + name;
			return;
		}
		std::memcpy(&fn, &sym, sizeof(fn));
	}

	void *handle_ = nullptr;
	iio_api api_;
	std::string error_;
};

const iio_api &iio()
{
	static const iio_library lib;
	if (!lib.api())
		throw backend_error("cannot load libiio: " + lib.error() +
				    " (install the libiio0 package for the iio backend)");
	return *lib.api();
}

} // namespace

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

namespace {

struct context_deleter {
	void operator()(iio_context *c) const { iio().iio_context_destroy(c); }
};
struct buffer_deleter {
	void operator()(iio_buffer *b) const { iio().iio_buffer_destroy(b); }
};
using context_ptr = std::unique_ptr<iio_context, context_deleter>;
using buffer_ptr = std::unique_ptr<iio_buffer, buffer_deleter>;

std::string errno_text(int err)
{
	char buf[128];
	iio().iio_strerror(err, buf, sizeof(buf));
	return buf;
}

std::string chan_id(const iio_channel *c)
{
	const char *id = iio().iio_channel_get_id(c);
	return id ? id : "";
}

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

// Decoding of one scan element: where it sits in a sample and how wide it is.
struct lane {
	iio_channel *chn = nullptr;
	iio_scaling scaling;
	std::ptrdiff_t offset = 0; // bytes from the start of a sample
	unsigned bytes = 0;
	bool is_signed = true;

	[[nodiscard]] bool present() const { return chn != nullptr; }

	[[nodiscard]] std::int64_t decode(const char *sample_start) const
	{
		unsigned char tmp[8] = {};
		iio().iio_channel_convert(chn, tmp, sample_start + offset);
		switch (bytes) {
		case 1: {
			std::uint8_t u;
			std::memcpy(&u, tmp, 1);
			return is_signed ? static_cast<std::int8_t>(u) : u;
		}
		case 2: {
			std::uint16_t u;
			std::memcpy(&u, tmp, 2);
			return is_signed ? static_cast<std::int16_t>(u) : u;
		}
		case 4: {
			std::uint32_t u;
			std::memcpy(&u, tmp, 4);
			return is_signed ? static_cast<std::int32_t>(u) : static_cast<std::int64_t>(u);
		}
		default: {
			std::int64_t v;
			std::memcpy(&v, tmp, 8);
			return v;
		}
		}
	}
};

// The IIO core names a driver's own trigger "<name>-dev<N>" for iio:deviceN.
std::string own_trigger_name(std::string_view name, std::string_view id)
{
	const auto digits = id.find_first_of("0123456789");
	return std::string(name) + "-dev" +
	       std::string(digits == std::string_view::npos ? std::string_view{} : id.substr(digits));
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

} // namespace

// A context whose buffer cannot be polled (libiio 0.24's network backend, for
// iiod over ip:, has no non-blocking mode): a reader thread does the blocking
// refills and hands each filled buffer to the event loop through an eventfd.
// It refills again only once the loop has consumed the buffer, since a refill
// reuses its memory; iio_buffer_cancel() ends a refill that blocks at close.
struct refill_thread {
	std::mutex m;
	std::condition_variable cv;
	bool filled = false;  // a refill result waits for the event loop
	bool holding = false; // the event loop is reading the filled buffer
	bool stop = false;
	ssize_t result = 0;
	int efd = -1;
	std::thread th;

	explicit refill_thread(iio_buffer *b) : efd(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC))
	{
		if (efd < 0)
			throw backend_error("cannot create an eventfd for the IIO reader: " +
					    std::string(std::strerror(errno)));
		th = std::thread([this, b] { run(b); });
	}
	refill_thread(const refill_thread &) = delete;
	refill_thread &operator=(const refill_thread &) = delete;

	void run(iio_buffer *b)
	{
		for (;;) {
			const ssize_t ret = iio().iio_buffer_refill(b);
			std::unique_lock<std::mutex> l(m);
			if (stop)
				return;
			result = ret;
			filled = true;
			const std::uint64_t one = 1;
			if (::write(efd, &one, sizeof(one)) < 0) {
				// The counter cannot overflow here: one write per refill.
			}
			cv.wait(l, [this] { return !filled || stop; });
			if (stop || ret < 0)
				return;
		}
	}

	// The event loop's side. Returns false when no refill is ready.
	bool take(ssize_t &ret)
	{
		std::uint64_t v;
		if (::read(efd, &v, sizeof(v)) < 0) {
			// Nothing counted: the flag below still decides.
		}
		std::lock_guard<std::mutex> l(m);
		if (holding) {
			holding = false;
			filled = false;
			cv.notify_one();
			return false;
		}
		if (!filled)
			return false;
		holding = true;
		ret = result;
		return true;
	}

	void finish(iio_buffer *b)
	{
		{
			std::lock_guard<std::mutex> l(m);
			stop = true;
		}
		cv.notify_one();
		iio().iio_buffer_cancel(b);
		if (th.joinable())
			th.join();
		::close(efd);
	}
};

struct iio_backend::impl {
	iio_options opts;
	context_ptr ctx;
	buffer_ptr buf;
	iio_device *dev = nullptr;
	sensor_info info;
	matrix3 mount = identity3;
	std::array<lane, 3> accel{};
	lane anglvel;
	lane temp;
	lane timestamp;
	std::size_t batch = 0;
	std::ptrdiff_t step = 0;
	// Samples of the last refill not yet handed over (max_samples was reached).
	const char *cursor = nullptr;
	const char *end = nullptr;
	std::uint64_t delivered = 0;
	int fd = -1;
	std::unique_ptr<refill_thread> reader; // only for unpollable contexts

	impl() = default;
	impl(const impl &) = delete;
	impl &operator=(const impl &) = delete;
	// The reader thread must be stopped before the buffer it refills goes.
	~impl() { close(); }

	void open();
	void close();
	iio_device *find_device() const;
	void configure();
	void start();
	void deliver(const char *p, const sample_sink &sink) const;
};

iio_device *iio_backend::impl::find_device() const
{
	const unsigned n = iio().iio_context_get_devices_count(ctx.get());
	for (unsigned i = 0; i < n; ++i) {
		iio_device *d = iio().iio_context_get_device(ctx.get(), i);
		if (iio().iio_device_is_trigger(d))
			continue;
		const char *name = iio().iio_device_get_name(d);
		const char *label = iio().iio_device_get_label(d);
		const char *id = iio().iio_device_get_id(d);
		if (!opts.device.empty()) {
			if (iio_device_matches(opts.device, name ? name : "", label ? label : "",
					       id ? id : ""))
				return d;
			continue;
		}
		if (match_iio_channels(describe_channels(d)).usable())
			return d;
	}
	return nullptr;
}

void iio_backend::impl::open()
{
	errno = 0;
	ctx.reset(iio().iio_create_context_from_uri(opts.uri.c_str()));
	if (!ctx) {
		const int err = errno ? errno : ENODEV;
		throw backend_error("cannot open IIO context '" + opts.uri + "': " + errno_text(err) +
				    " (URIs look like local:, ip:HOST, usb:BUS.DEV.INTF)");
	}
	dev = find_device();
	if (!dev) {
		ctx.reset();
		if (!opts.device.empty())
			throw backend_error("no IIO device named or labelled '" + opts.device +
					    "' in '" + opts.uri + "' (is the driver loaded? see iio_info -u " +
					    opts.uri + ")");
		throw backend_error("no IIO device with buffered accel x/y channels in '" + opts.uri +
				    "' (is the driver loaded? see iio_info -u " + opts.uri + ")");
	}
	configure();
	start();
}

void iio_backend::impl::configure()
{
	const auto descs = describe_channels(dev);
	const auto map = match_iio_channels(descs);
	const char *name = iio().iio_device_get_name(dev);
	const char *id = iio().iio_device_get_id(dev);
	const char *label = iio().iio_device_get_label(dev);
	if (!map.usable())
		throw backend_error(std::string("IIO device '") + (name ? name : id) +
				    "' has no buffered accel x/y channels: not an accelerometer");

	const unsigned nch = iio().iio_device_get_channels_count(dev);
	for (unsigned i = 0; i < nch; ++i)
		iio().iio_channel_disable(iio().iio_device_get_channel(dev, i));

	auto bind = [&](lane &l, int index, bool scaled) {
		l = lane{};
		if (index < 0)
			return;
		l.chn = iio().iio_device_get_channel(dev, static_cast<unsigned>(index));
		const iio_data_format *fmt = iio().iio_channel_get_data_format(l.chn);
		l.bytes = fmt->length / 8;
		l.is_signed = fmt->is_signed;
		if (l.bytes != 1 && l.bytes != 2 && l.bytes != 4 && l.bytes != 8)
			throw backend_error("IIO channel " + chan_id(l.chn) + " has an unsupported " +
					    std::to_string(fmt->length) + "-bit storage");
		if (scaled)
			l.scaling = {read_channel_attr(l.chn, "scale", 1.0),
				     read_channel_attr(l.chn, "offset", 0.0)};
		iio().iio_channel_enable(l.chn);
	};
	for (std::size_t a = 0; a < 3; ++a)
		bind(accel[a], map.accel[a], true);
	bind(anglvel, map.anglvel_z, true);
	bind(temp, map.temp, true);
	bind(timestamp, map.timestamp, false);

	// The ABI puts the matrix on the channel type (in_accel_mount_matrix), which
	// libiio shows as a channel attribute of every accel channel; some drivers
	// have one for the whole device.
	mount = identity3;
	std::string mm;
	char text[256];
	if (iio().iio_channel_find_attr(accel[0].chn, "mount_matrix") &&
	    iio().iio_channel_attr_read(accel[0].chn, "mount_matrix", text, sizeof(text)) > 0)
		mm = text;
	if (mm.empty())
		mm = read_device_attr(dev, "in_accel_mount_matrix");
	if (mm.empty())
		mm = read_device_attr(dev, "in_mount_matrix");
	if (mm.empty())
		mm = read_device_attr(dev, "mount_matrix");
	mount = iio_mount_matrix(mm);

	// The device's own trigger (<name>-dev<N>) when it has one; otherwise the
	// trigger already set (e.g. an hrtimer set up by the integrator) is kept.
	const std::string own = own_trigger_name(name ? name : "", id ? id : "");
	const unsigned ndev = iio().iio_context_get_devices_count(ctx.get());
	for (unsigned i = 0; i < ndev; ++i) {
		const iio_device *t = iio().iio_context_get_device(ctx.get(), i);
		const char *tname = iio().iio_device_get_name(t);
		if (iio().iio_device_is_trigger(t) && tname && own == tname) {
			const int ret = iio().iio_device_set_trigger(dev, t);
			if (ret < 0 && ret != -EBUSY)
				throw backend_error("cannot set trigger " + own + " on " + id + ": " +
						    errno_text(-ret));
			break;
		}
	}

	if (opts.sample_rate_hz > 0.0 && iio().iio_device_find_attr(dev, "sampling_frequency")) {
		const int ret = iio().iio_device_attr_write_double(dev, "sampling_frequency",
							     opts.sample_rate_hz);
		if (ret < 0)
			throw backend_error("IIO device " + std::string(id) +
					    " refuses sampling_frequency " +
					    std::to_string(opts.sample_rate_hz) + " Hz: " +
					    errno_text(-ret) + " (see sampling_frequency_available)");
	}
	double rate = 0.0;
	if (iio().iio_device_find_attr(dev, "sampling_frequency") &&
	    iio().iio_device_attr_read_double(dev, "sampling_frequency", &rate) < 0)
		rate = 0.0;

	info = {};
	info.model = name ? name : id;
	info.serial = read_device_attr(dev, "serial_number");
	info.description = opts.uri + " " + id + (label && *label ? std::string(" (") + label + ")" : "");
	info.accel_axes = map.accel_axes();
	info.has_gyro = anglvel.present();
	info.has_temperature = temp.present();
	info.sample_rate_hz = rate;
	info.mount = mount;

	batch = opts.batch;
	if (batch == 0)
		batch = rate > 0.0 ? static_cast<std::size_t>(std::ceil(rate / 20.0)) : 16;
	if (batch < 1)
		batch = 1;
}

void iio_backend::impl::start()
{
	errno = 0;
	buf.reset(iio().iio_device_create_buffer(dev, batch, false));
	if (!buf) {
		const int err = errno ? errno : EIO;
		throw backend_error(std::string("cannot start buffered capture on ") +
				    iio().iio_device_get_id(dev) + ": " + errno_text(err) +
				    (err == EBUSY ? " (another program holds the buffer)" : ""));
	}
	const int nb = iio().iio_buffer_set_blocking_mode(buf.get(), false);
	const int pfd = nb < 0 ? nb : iio().iio_buffer_get_poll_fd(buf.get());
	if (pfd >= 0) {
		fd = pfd;
	} else {
		if (nb == 0)
			iio().iio_buffer_set_blocking_mode(buf.get(), true);
		reader = std::make_unique<refill_thread>(buf.get());
		fd = reader->efd;
	}
	cursor = end = nullptr;
	step = 0;
}

void iio_backend::impl::close()
{
	if (reader) {
		reader->finish(buf.get());
		reader.reset();
	}
	buf.reset();
	ctx.reset();
	dev = nullptr;
	fd = -1;
	cursor = end = nullptr;
	for (auto &l : accel)
		l = lane{};
	anglvel = temp = timestamp = lane{};
}

void iio_backend::impl::deliver(const char *p, const sample_sink &sink) const
{
	sample s;
	s.accel_axes = accel[2].present() ? 3u : 2u;
	for (std::size_t a = 0; a < 3; ++a)
		if (accel[a].present())
			s.accel[a] = iio_accel_to_g(static_cast<double>(accel[a].decode(p)),
						    accel[a].scaling);
	if (anglvel.present())
		s.yaw_rate = iio_anglvel_to_dps(static_cast<double>(anglvel.decode(p)), anglvel.scaling);
	if (temp.present())
		s.temperature = iio_temp_to_celsius(static_cast<double>(temp.decode(p)), temp.scaling);
	if (timestamp.present())
		s.time = std::chrono::nanoseconds(timestamp.decode(p));
	sink(s);
}

iio_backend::iio_backend(iio_options options) : impl_(std::make_unique<impl>())
{
	impl_->opts = std::move(options);
	impl_->open();
}

iio_backend::~iio_backend() = default;

const sensor_info &iio_backend::info() const { return impl_->info; }
int iio_backend::poll_fd() const { return impl_->fd; }
const matrix3 &iio_backend::mount_matrix() const { return impl_->mount; }
std::uint64_t iio_backend::samples_read() const { return impl_->delivered; }

read_status iio_backend::read(const sample_sink &sink, std::size_t max_samples)
{
	auto &d = *impl_;
	if (!d.buf)
		return read_status::device_lost;
	std::size_t n = 0;
	while (n < max_samples) {
		if (d.cursor >= d.end) {
			ssize_t ret = 0;
			if (d.reader) {
				// Hand the consumed buffer back, then take a new one if ready.
				if (!d.reader->take(ret) && !d.reader->take(ret))
					break;
			} else {
				ret = iio().iio_buffer_refill(d.buf.get());
			}
			if (ret == -EAGAIN || ret == -EINTR || ret == 0)
				break;
			if (ret < 0) {
				if (lost_device_error(ret)) {
					d.close();
					return read_status::device_lost;
				}
				throw backend_error("reading the IIO buffer failed: " +
						    errno_text(static_cast<int>(-ret)));
			}
			const char *start = static_cast<const char *>(iio().iio_buffer_start(d.buf.get()));
			d.step = iio().iio_buffer_step(d.buf.get());
			auto place = [&](lane &l) {
				if (l.present())
					l.offset = static_cast<const char *>(
							   iio().iio_buffer_first(d.buf.get(), l.chn)) -
						   start;
			};
			for (auto &l : d.accel)
				place(l);
			place(d.anglvel);
			place(d.temp);
			place(d.timestamp);
			d.cursor = start;
			d.end = static_cast<const char *>(iio().iio_buffer_end(d.buf.get()));
			if (d.step <= 0)
				d.end = d.cursor;
		}
		for (; d.cursor + d.step <= d.end && n < max_samples; d.cursor += d.step, ++n)
			d.deliver(d.cursor, sink);
		if (d.cursor + d.step > d.end)
			d.cursor = d.end;
	}
	d.delivered += n;
	return read_status::ok;
}

bool iio_backend::reconnect()
{
	auto &d = *impl_;
	d.close();
	try {
		d.open();
		return true;
	} catch (const backend_error &) {
		d.close();
		return false;
	}
}

} // namespace tilt
