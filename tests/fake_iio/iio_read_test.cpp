// SPDX-License-Identifier: MIT
// The iio backend's read path on the host, against the fake libiio: known bytes
// in each scan type and endianness give known values out; the configuration the
// backend applies; device loss; and the refill thread (for contexts without a
// poll fd) starting, delivering and stopping without leaking a thread or an fd.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <poll.h>

#include "fake_iio.hpp"
#include "tilt/error.hpp"
#include "tilt/iio_backend.hpp"
#include "tilt/iio_scan.hpp"
#include "tilt/units.hpp"

using namespace tilt;
using fake_iio::scan_format;
using ::testing::HasSubstr;

namespace {

using bytes = std::vector<unsigned char>;

// 1 g per 16384 LSB, 10 °/s per 800 LSB, 25 °C at 0 LSB and 4 m°C per LSB: the
// ADXC150x driver's scales.
const std::string accel_scale = "0.000598550415039"; // 9.80665 / 16384
const double accel_lsb_g = 0.000598550415039 / standard_gravity;
const std::string gyro_scale = "0.000218166156499"; // (π / 180) / 80
const double gyro_lsb_dps = 0.000218166156499 * 180.0 / std::numbers::pi;

fake_iio::channel_spec scaled(std::string id, iio_data_format f, const std::string &scale,
			      const std::string &offset = "")
{
	fake_iio::channel_spec c{std::move(id), f, {{"scale", scale}}};
	if (!offset.empty())
		c.attrs["offset"] = offset;
	return c;
}

// The ADXC1501 as its driver presents it, with its own trigger and a channel of
// another kind that must stay disabled.
fake_iio::context_spec adxc1501(bool pollable = true)
{
	fake_iio::device_spec dev;
	dev.id = "iio:device0";
	dev.name = "adxc1501";
	dev.channels = {
		scaled("accel_x", scan_format(false, true, 16, 16), accel_scale),
		scaled("accel_y", scan_format(true, true, 16, 16), accel_scale),
		scaled("accel_z", scan_format(false, false, 16, 16), accel_scale),
		scaled("anglvel_z", scan_format(true, true, 32, 32), gyro_scale),
		scaled("temp", scan_format(false, true, 12, 16, 4), "4", "6250"),
		{"voltage0", scan_format(false, false, 16, 16), {}},
		{"timestamp", scan_format(false, true, 64, 64), {}},
	};
	dev.channels[0].attrs["mount_matrix"] = "0, 1, 0; -1, 0, 0; 0, 0, 1";
	dev.attrs = {{"sampling_frequency", "1000"},
		     {"sampling_frequency_available", "250 500 1000 2000"},
		     {"serialnumber", "4711"}};
	fake_iio::device_spec trig;
	trig.id = "trigger0";
	trig.name = "adxc1501-dev0";
	trig.trigger = true;
	fake_iio::context_spec ctx;
	ctx.devices = {trig, dev};
	ctx.pollable = pollable;
	return ctx;
}

iio_options fake_options()
{
	iio_options o;
	o.uri = "fake:";
	return o;
}

// One sample, each channel's bytes put at the offset the buffer gives it.
struct sample_bytes {
	bytes b = bytes(fake_iio::sample_size(), 0xa5); // padding is not read
	sample_bytes &set(const std::string &id, const bytes &v)
	{
		std::memcpy(b.data() + fake_iio::offset_of(id), v.data(), v.size());
		return *this;
	}
};

bytes concat(const std::vector<bytes> &samples)
{
	bytes out;
	for (const auto &s : samples)
		out.insert(out.end(), s.begin(), s.end());
	return out;
}

// A plain sample: accel x/y/z = 0, 0, 1 g at 25 °C, time t.
bytes level_at(std::uint8_t t)
{
	return sample_bytes()
		.set("accel_x", {0x00, 0x00})
		.set("accel_y", {0x00, 0x00})
		.set("accel_z", {0x00, 0x40})
		.set("anglvel_z", {0, 0, 0, 0})
		.set("temp", {0x00, 0x00})
		.set("timestamp", {t, 0, 0, 0, 0, 0, 0, 0})
		.b;
}

std::vector<sample> read_all(iio_backend &b, std::size_t max = 1000)
{
	std::vector<sample> out;
	EXPECT_EQ(b.read([&](const sample &s) { out.push_back(s); }, max), read_status::ok);
	return out;
}

std::size_t count_entries(const char *dir)
{
	std::size_t n = 0;
	for ([[maybe_unused]] const auto &e : std::filesystem::directory_iterator(dir))
		++n;
	return n;
}

// The threads of this process once a joined thread is gone: pthread_join returns
// when the thread has left its code, and the kernel drops its /proc/self/task
// entry a moment later, so a count right after the join can still see it.
// Waits until at most `expected` are left (2 s at most), then counts.
std::size_t threads_after_join(std::size_t expected)
{
	for (int i = 0; i < 200 && count_entries("/proc/self/task") > expected; ++i)
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	return count_entries("/proc/self/task");
}

// Waits (bounded by the test's ctest timeout, not asserted) until fd is readable.
bool wait_readable(int fd)
{
	pollfd p{fd, POLLIN, 0};
	return ::poll(&p, 1, 60000) == 1 && (p.revents & POLLIN);
}

class IioRead : public ::testing::Test {
protected:
	void SetUp() override { fake_iio::install(adxc1501()); }
	void TearDown() override
	{
		EXPECT_EQ(fake_iio::stats().contexts_alive, 0) << "a context leaked";
		EXPECT_EQ(fake_iio::stats().buffers_alive, 0) << "a buffer leaked";
	}
};

} // namespace

// ---------------------------------------------------------------- decoding

TEST(IioScan, EveryTypeAndEndianness)
{
	struct item {
		iio_scan_type t;
		bytes in;
		std::int64_t out;
	};
	const item items[] = {
		{{16, 16, 0, true, false}, {0x00, 0xc0}, -16384},           // le:s16/16
		{{16, 16, 0, true, true}, {0xc0, 0x00}, -16384},            // be:s16/16
		{{16, 16, 0, false, false}, {0x00, 0xc0}, 49152},           // le:u16/16
		{{16, 16, 0, false, true}, {0xff, 0xff}, 65535},            // be:u16/16
		{{32, 32, 0, true, false}, {0xe0, 0xfc, 0xff, 0xff}, -800}, // le:s32/32
		{{32, 32, 0, true, true}, {0xff, 0xff, 0xfc, 0xe0}, -800},  // be:s32/32
		{{32, 32, 0, false, true}, {0xff, 0xff, 0xfc, 0xe0}, 4294966496},
		{{16, 12, 4, true, false}, {0x60, 0xff}, -10},  // le:s12/16>>4, 0xff6
		{{16, 12, 4, false, false}, {0x60, 0xff}, 4086}, // le:u12/16>>4
		{{16, 12, 0, true, true}, {0xf8, 0x00}, -2048},  // be:s12/16: top bits are not value
		{{16, 12, 0, true, true}, {0x07, 0xff}, 2047},
		{{32, 20, 4, true, true}, {0x00, 0x80, 0x00, 0x0f}, -524288}, // be:s20/32>>4, junk below
		{{8, 8, 0, true, false}, {0x80}, -128},
		{{8, 6, 2, false, false}, {0xff}, 63},
		{{64, 64, 0, true, false}, {0x15, 0x81, 0xe9, 0x7d, 0xf4, 0x10, 0x22, 0x11}, 0x112210f47de98115},
		{{64, 64, 0, true, true}, {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xfe}, -2},
	};
	for (const auto &i : items) {
		SCOPED_TRACE(to_string(i.t));
		EXPECT_NO_THROW(check_scan_type(i.t, "x"));
		EXPECT_EQ(decode_scan_element(i.t, i.in.data()), i.out);
	}
}

TEST(IioScan, TypesTheDecoderCannotHandleAreRefused)
{
	auto refusal = [](iio_scan_type t) {
		try {
			check_scan_type(t, "accel_x");
		} catch (const backend_error &e) {
			return std::string(e.what());
		}
		return std::string("accepted");
	};
	EXPECT_THAT(refusal({24, 24, 0, true, false}), HasSubstr("IIO channel accel_x has scan type le:s24/24>>0: unsupported 24-bit storage"));
	EXPECT_THAT(refusal({16, 0, 0, true, false}), HasSubstr("does not fit"));
	EXPECT_THAT(refusal({16, 14, 4, true, false}), HasSubstr("does not fit"));
	EXPECT_THAT(refusal({16, 16, 16, true, false}), HasSubstr("does not fit"));
	EXPECT_THAT(refusal({16, 16, 0, true, false, 2}), HasSubstr("repeated"));
}

// ---------------------------------------------------------------- the read path

TEST_F(IioRead, KnownBytesGiveKnownValues)
{
	iio_backend b(fake_options());
	const bytes s = sample_bytes()
				.set("accel_x", {0x00, 0xc0})             // le:s16 -16384: -1 g
				.set("accel_y", {0x20, 0x00})             // be:s16 8192: 0.5 g
				.set("accel_z", {0x00, 0xc0})             // le:u16 49152: 3 g
				.set("anglvel_z", {0xff, 0xff, 0xfc, 0xe0}) // be:s32 -800: -10 °/s
				.set("temp", {0x60, 0xff})                // le:s12/16>>4 -10: 24.96 °C
				.set("timestamp", {0xcb, 0x04, 0xfb, 0x71, 0x1f, 0x01, 0, 0})
				.b;
	fake_iio::queue_refill(s);
	const auto got = read_all(b);
	ASSERT_EQ(got.size(), 1u);
	const sample &x = got[0];
	EXPECT_EQ(x.accel_axes, 3u);
	EXPECT_NEAR(x.accel[0].value(), -16384 * accel_lsb_g, 1e-12);
	EXPECT_NEAR(x.accel[0].value(), -1.0, 1e-9);
	EXPECT_NEAR(x.accel[1].value(), 0.5, 1e-9);
	EXPECT_NEAR(x.accel[2].value(), 3.0, 1e-9);
	EXPECT_NEAR(x.yaw_rate.value(), -800 * gyro_lsb_dps, 1e-12);
	EXPECT_NEAR(x.yaw_rate.value(), -10.0, 1e-6);
	EXPECT_NEAR(x.temperature.value(), (-10 + 6250) * 4 / 1000.0, 1e-12);
	EXPECT_EQ(x.time.count(), 1234567890123);
	EXPECT_EQ(b.samples_read(), 1u);
}

TEST_F(IioRead, ConfigurationIsAppliedToTheDevice)
{
	auto o = fake_options();
	o.sample_rate_hz = 500;
	iio_backend b(o);
	const auto st = fake_iio::stats();
	EXPECT_EQ(st.trigger, "adxc1501-dev0");
	EXPECT_EQ(fake_iio::device_attr("iio:device0", "sampling_frequency"), "500");
	// The roles and nothing else, and a non-blocking buffer of 500 / 20 samples.
	EXPECT_THAT(st.enabled, ::testing::ElementsAre("accel_x", "accel_y", "accel_z", "anglvel_z",
						       "temp", "timestamp"));
	EXPECT_FALSE(st.blocking);
	EXPECT_EQ(st.buffer_samples, 25u);
	EXPECT_GE(b.poll_fd(), 0);
	// Its fd would wake the loop per sample: read on a clock, 25 samples at 500 Hz.
	EXPECT_EQ(b.batch_interval(), std::chrono::milliseconds(50));
	// The kernel's layout: s16 ×3 at 0/2/4, s32 at 8 (aligned to 4), s16 at 12,
	// voltage0 left out, s64 at 16 (aligned to 8).
	EXPECT_EQ(fake_iio::offset_of("anglvel_z"), 8u);
	EXPECT_EQ(fake_iio::offset_of("timestamp"), 16u);
	EXPECT_EQ(fake_iio::sample_size(), 24u);

	const auto &info = b.info();
	EXPECT_EQ(info.model, "adxc1501");
	EXPECT_EQ(info.serial, "4711");
	EXPECT_EQ(info.description, "fake: iio:device0");
	EXPECT_EQ(info.accel_axes, 3u);
	EXPECT_TRUE(info.has_gyro);
	EXPECT_TRUE(info.has_temperature);
	EXPECT_EQ(info.sample_rate_hz, 500.0);
	EXPECT_EQ(b.mount_matrix()[0][1], 1.0);
	EXPECT_EQ(b.mount_matrix()[1][0], -1.0);
	EXPECT_EQ(info.mount, b.mount_matrix());
}

TEST_F(IioRead, RefusedRateAndUnsupportedScanTypeAreNamed)
{
	auto o = fake_options();
	o.sample_rate_hz = 333;
	try {
		iio_backend b(o);
		FAIL() << "opened at 333 Hz";
	} catch (const backend_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("iio:device0 refuses sampling_frequency 333"));
	}
	auto spec = adxc1501();
	spec.devices[1].channels[1].format = scan_format(false, true, 24, 24);
	fake_iio::install(spec);
	try {
		iio_backend b(fake_options());
		FAIL() << "opened with a 24-bit storage";
	} catch (const backend_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("IIO channel accel_y has scan type le:s24/24>>0"));
	}
}

TEST_F(IioRead, TwoAxisPartWithoutOptionalChannels)
{
	fake_iio::device_spec dev;
	dev.id = "iio:device3";
	dev.name = "adxc1500";
	dev.label = "chassis";
	dev.channels = {scaled("accel_y", scan_format(true, true, 16, 16), accel_scale),
			scaled("accel_x", scan_format(true, true, 16, 16), accel_scale)};
	fake_iio::context_spec ctx;
	ctx.devices = {dev};
	fake_iio::install(ctx);
	auto o = fake_options();
	o.device = "chassis";
	iio_backend b(o);
	EXPECT_EQ(b.info().accel_axes, 2u);
	EXPECT_FALSE(b.info().has_gyro);
	EXPECT_FALSE(b.info().has_temperature);
	EXPECT_EQ(b.info().description, "fake: iio:device3 (chassis)");
	EXPECT_EQ(fake_iio::stats().buffer_samples, 16u); // no rate known
	fake_iio::queue_refill(sample_bytes().set("accel_x", {0x40, 0x00}).set("accel_y", {0xe0, 0x00}).b);
	const auto got = read_all(b);
	ASSERT_EQ(got.size(), 1u);
	EXPECT_EQ(got[0].accel_axes, 2u);
	EXPECT_NEAR(got[0].accel[0].value(), 1.0, 1e-9);
	EXPECT_NEAR(got[0].accel[1].value(), -0.5, 1e-9);
}

TEST_F(IioRead, EverySampleIsDeliveredOnceAcrossRefillsAndLimits)
{
	iio_backend b(fake_options());
	fake_iio::queue_refill(concat({level_at(1), level_at(2), level_at(3)}));
	fake_iio::queue_refill(concat({level_at(4), level_at(5)}));
	std::vector<std::int64_t> times;
	const sample_sink sink = [&](const sample &s) { times.push_back(s.time.count()); };
	EXPECT_EQ(b.read(sink, 2), read_status::ok);
	EXPECT_EQ(times, (std::vector<std::int64_t>{1, 2}));
	EXPECT_EQ(b.read(sink, 100), read_status::ok); // the rest of the first, all of the second
	EXPECT_EQ(times, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
	EXPECT_EQ(b.read(sink, 100), read_status::ok); // nothing ready: -EAGAIN is not an error
	EXPECT_EQ(times.size(), 5u);
	EXPECT_EQ(b.samples_read(), 5u);
	// A partial sample at the end of a refill is not decoded from beyond it.
	bytes torn = level_at(6);
	torn.resize(torn.size() - 1);
	fake_iio::queue_refill(concat({level_at(7), torn}));
	EXPECT_EQ(b.read(sink, 100), read_status::ok);
	EXPECT_EQ(times.back(), 7);
	EXPECT_EQ(times.size(), 6u);
}

TEST_F(IioRead, DeviceLossClosesAndReconnectReopens)
{
	iio_backend b(fake_options());
	fake_iio::queue_refill(level_at(1));
	fake_iio::queue_refill_error(-ENODEV);
	std::size_t n = 0;
	const sample_sink sink = [&](const sample &) { ++n; };
	EXPECT_EQ(b.read(sink, 100), read_status::device_lost);
	EXPECT_EQ(n, 1u); // what came before the loss is delivered
	EXPECT_EQ(b.poll_fd(), -1);
	EXPECT_EQ(b.batch_interval(), std::chrono::microseconds(0)) << "nothing to read on a clock";
	EXPECT_EQ(fake_iio::stats().buffers_alive, 0);
	EXPECT_EQ(fake_iio::stats().contexts_alive, 0);
	EXPECT_EQ(b.read(sink, 100), read_status::device_lost);

	// Gone for good: reconnect fails, and keeps failing cleanly.
	fake_iio::uninstall();
	EXPECT_FALSE(b.reconnect());
	EXPECT_FALSE(b.reconnect());
	EXPECT_EQ(b.read(sink, 100), read_status::device_lost);

	// Back: reconnect opens it again and reading goes on.
	fake_iio::install(adxc1501());
	EXPECT_TRUE(b.reconnect());
	EXPECT_GE(b.poll_fd(), 0);
	fake_iio::queue_refill(level_at(9));
	EXPECT_EQ(b.read(sink, 100), read_status::ok);
	EXPECT_EQ(n, 2u);
}

TEST_F(IioRead, EveryLossErrnoIsALossAndOthersAreErrors)
{
	for (const int e : {ENODEV, EBADF, ENXIO, EIO, EPIPE, ECONNRESET, ESHUTDOWN, ENOENT, ETIMEDOUT}) {
		fake_iio::install(adxc1501());
		iio_backend b(fake_options());
		fake_iio::queue_refill_error(-e);
		EXPECT_EQ(b.read([](const sample &) {}, 10), read_status::device_lost) << e;
	}
	fake_iio::install(adxc1501());
	iio_backend b(fake_options());
	fake_iio::queue_refill_error(-EINVAL);
	try {
		(void)b.read([](const sample &) {}, 10);
		FAIL() << "EINVAL passed";
	} catch (const backend_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("reading the IIO buffer failed: Invalid argument"));
	}
}

TEST_F(IioRead, OpenFailuresAreNamedAndLeakNothing)
{
	fake_iio::fail_create_buffer(EBUSY);
	try {
		iio_backend b(fake_options());
		FAIL() << "opened a busy buffer";
	} catch (const backend_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("cannot start buffered capture on iio:device0"));
		EXPECT_THAT(e.what(), HasSubstr("another program holds the buffer"));
	}
	fake_iio::install(adxc1501());
	auto o = fake_options();
	o.device = "adxc1500";
	EXPECT_THROW(iio_backend{o}, backend_error);
	o.uri = "fake:other";
	EXPECT_THROW(iio_backend{o}, backend_error);
}

// ---------------------------------------------------------------- the refill thread

TEST_F(IioRead, UnpollableContextReadsThroughTheRefillThread)
{
	const std::size_t threads = count_entries("/proc/self/task");
	const std::size_t fds = count_entries("/proc/self/fd");
	fake_iio::install(adxc1501(false));
	{
		iio_backend b(fake_options());
		EXPECT_TRUE(fake_iio::stats().blocking);
		EXPECT_EQ(count_entries("/proc/self/task"), threads + 1);
		const int fd = b.poll_fd();
		ASSERT_GE(fd, 0);
		EXPECT_EQ(b.batch_interval(), std::chrono::microseconds(0))
			<< "the thread's eventfd wakes once per batch: poll it";
		// Nothing yet: the thread blocks in refill, the fd is quiet.
		pollfd p{fd, POLLIN, 0};
		EXPECT_EQ(::poll(&p, 1, 0), 0);
		EXPECT_EQ(read_all(b).size(), 0u);

		fake_iio::queue_refill(concat({level_at(1), level_at(2), level_at(3)}));
		ASSERT_TRUE(wait_readable(fd));
		std::vector<std::int64_t> times;
		const sample_sink sink = [&](const sample &s) { times.push_back(s.time.count()); };
		EXPECT_EQ(b.read(sink, 2), read_status::ok);
		// Samples left over: the fd stays readable so the event loop comes back.
		EXPECT_EQ(::poll(&p, 1, 0), 1);
		EXPECT_EQ(b.read(sink, 100), read_status::ok);
		EXPECT_EQ(times, (std::vector<std::int64_t>{1, 2, 3}));

		// The next refill only once the last was consumed: it is there next.
		fake_iio::queue_refill(level_at(4));
		ASSERT_TRUE(wait_readable(fd));
		EXPECT_EQ(b.read(sink, 100), read_status::ok);
		EXPECT_EQ(times.back(), 4);
		// Destroyed while the thread blocks in a refill: cancelled and joined.
	}
	EXPECT_EQ(fake_iio::stats().cancels, 1);
	EXPECT_EQ(threads_after_join(threads), threads);
	EXPECT_EQ(count_entries("/proc/self/fd"), fds);
}

TEST_F(IioRead, RefillThreadStopsWithAResultPending)
{
	const std::size_t threads = count_entries("/proc/self/task");
	fake_iio::install(adxc1501(false));
	{
		iio_backend b(fake_options());
		fake_iio::queue_refill(level_at(1));
		ASSERT_TRUE(wait_readable(b.poll_fd()));
		// Destroyed with a filled buffer nobody took.
	}
	EXPECT_EQ(threads_after_join(threads), threads);
	{
		iio_backend b(fake_options());
		fake_iio::queue_refill(level_at(1));
		ASSERT_TRUE(wait_readable(b.poll_fd()));
		EXPECT_EQ(read_all(b).size(), 1u);
		// Destroyed holding the buffer the thread waits to get back.
	}
	EXPECT_EQ(threads_after_join(threads), threads);
}

TEST_F(IioRead, DeviceLossThroughTheRefillThread)
{
	const std::size_t threads = count_entries("/proc/self/task");
	fake_iio::install(adxc1501(false));
	iio_backend b(fake_options());
	fake_iio::queue_refill_error(-EPIPE); // iiod went away
	ASSERT_TRUE(wait_readable(b.poll_fd()));
	EXPECT_EQ(b.read([](const sample &) {}, 100), read_status::device_lost);
	EXPECT_EQ(b.poll_fd(), -1);
	EXPECT_EQ(threads_after_join(threads), threads);
	EXPECT_EQ(fake_iio::stats().buffers_alive, 0);

	EXPECT_TRUE(b.reconnect());
	fake_iio::queue_refill(level_at(5));
	ASSERT_TRUE(wait_readable(b.poll_fd()));
	EXPECT_EQ(read_all(b).size(), 1u);
}
