// SPDX-License-Identifier: MIT
// The libiio 0.24 backend: opens the context and the device, starts buffered
// capture and turns each refill into samples. libiio hands over raw scan
// elements; decoding (iio_scan.cpp) and scale/offset are done here, once per
// sample, from what was read when the device was opened. The library itself
// (iio_library), the reader thread for unpollable contexts (iio_refill_thread)
// and the device's channels and attributes (iio_device) live beside this file.
#include "tilt/iio_backend.hpp"

#include <cerrno>
#include <string>

#include "iio_device.hpp"
#include "iio_library.hpp"
#include "iio_refill_thread.hpp"
#include "tilt/errno_text.hpp"
#include "tilt/error.hpp"

namespace tilt {

using namespace iio_detail;

struct iio_backend::impl {
	iio_options opts;
	context_ptr ctx;
	buffer_ptr buf;
	iio_device *dev = nullptr;
	sensor_info info;
	matrix3 mount = identity3;
	lanes lane;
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
	void configure();
	void start();
	void close();
	// The next filled buffer: true when one is ready. device_lost leaves the
	// backend closed.
	bool refill(read_status &status);
};

void iio_backend::impl::open()
{
	errno = 0;
	ctx.reset(iio().iio_create_context_from_uri(opts.uri.c_str()));
	if (!ctx) {
		const int err = errno ? errno : ENODEV;
		throw backend_error("cannot open IIO context '" + opts.uri + "': " + errno_text(err) +
				    " (URIs look like local:, ip:HOST, usb:BUS.DEV.INTF)");
	}
	dev = find_device(ctx.get(), opts.device);
	if (!dev) {
		ctx.reset();
		const std::string hint = " (is the driver loaded? see iio_info -u " + opts.uri + ")";
		if (!opts.device.empty())
			throw backend_error("no IIO device named or labelled '" + opts.device + "' in '" +
					    opts.uri + "'" + hint);
		throw backend_error("no IIO device with buffered accel x/y channels in '" + opts.uri +
				    "'" + hint);
	}
	configure();
	start();
}

void iio_backend::impl::configure()
{
	const device_names names = names_of(dev);
	lane = bind_lanes(dev, names);
	mount = read_mount_matrix(dev, lane.accel[0].chn);
	select_own_trigger(ctx.get(), dev, names);
	const double rate = apply_sample_rate(dev, names, opts.sample_rate_hz);
	info = describe_sensor(dev, names, opts.uri, lane, rate);
	info.mount = mount;
	batch = batch_size(opts.batch, rate);
}

void iio_backend::impl::start()
{
	errno = 0;
	buf.reset(iio().iio_device_create_buffer(dev, batch, false));
	if (!buf) {
		const int err = errno ? errno : EIO;
		throw backend_error("cannot start buffered capture on " + names_of(dev).id + ": " +
				    errno_text(err) +
				    (err == EBUSY ? " (another program holds the buffer)" : ""));
	}
	const int nb = iio().iio_buffer_set_blocking_mode(buf.get(), false);
	const int pfd = nb < 0 ? nb : iio().iio_buffer_get_poll_fd(buf.get());
	if (pfd >= 0) {
		fd = pfd;
	} else {
		if (nb == 0)
			(void)iio().iio_buffer_set_blocking_mode(buf.get(), true);
		reader = std::make_unique<refill_thread>(buf.get());
		fd = reader->fd();
	}
	cursor = end = nullptr;
	step = 0;
}

void iio_backend::impl::close()
{
	reader.reset(); // joins the thread while the buffer still exists
	buf.reset();
	ctx.reset();
	dev = nullptr;
	fd = -1;
	cursor = end = nullptr;
	lane = {};
}

bool iio_backend::impl::refill(read_status &status)
{
	ssize_t ret = 0;
	if (reader) {
		// Hand the consumed buffer back, then take a new one if ready.
		if (!reader->take(ret) && !reader->take(ret))
			return false;
	} else {
		ret = iio().iio_buffer_refill(buf.get());
	}
	if (ret == -EAGAIN || ret == -EINTR || ret == 0)
		return false;
	if (ret < 0) {
		if (lost_device_error(ret)) {
			close();
			status = read_status::device_lost;
			return false;
		}
		throw backend_error("reading the IIO buffer failed: " + errno_text(static_cast<int>(ret)));
	}
	lane.place(buf.get());
	step = iio().iio_buffer_step(buf.get());
	cursor = static_cast<const char *>(iio().iio_buffer_start(buf.get()));
	end = static_cast<const char *>(iio().iio_buffer_end(buf.get()));
	if (step <= 0 || end < cursor)
		end = cursor;
	return true;
}

iio_backend::iio_backend(iio_options options) : impl_(std::make_unique<impl>())
{
	impl_->opts = std::move(options);
	impl_->open();
}

iio_backend::~iio_backend() = default;

const sensor_info &iio_backend::info() const { return impl_->info; }
int iio_backend::poll_fd() const { return impl_->fd; }
std::chrono::microseconds iio_backend::batch_interval() const
{
	const auto &d = *impl_;
	return d.buf && !d.reader ? batch_duration(d.batch, d.info.sample_rate_hz)
				  : std::chrono::microseconds{};
}
const matrix3 &iio_backend::mount_matrix() const { return impl_->mount; }
std::uint64_t iio_backend::samples_read() const { return impl_->delivered; }

read_status iio_backend::read(const sample_sink &sink, std::size_t max_samples)
{
	auto &d = *impl_;
	if (!d.buf)
		return read_status::device_lost;
	read_status status = read_status::ok;
	std::size_t n = 0;
	while (n < max_samples) {
		if (d.cursor >= d.end && !d.refill(status))
			break;
		for (; d.end - d.cursor >= d.step && n < max_samples; d.cursor += d.step, ++n)
			sink(d.lane.decode(d.cursor));
		if (d.end - d.cursor < d.step)
			d.cursor = d.end;
	}
	if (d.reader && d.cursor < d.end)
		d.reader->rearm();
	d.delivered += n;
	return status;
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
