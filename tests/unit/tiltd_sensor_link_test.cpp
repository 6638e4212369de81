// SPDX-License-Identifier: MIT
// The sensor link on the simulated part, without a loop or a bus: opening,
// reading, the loss of the device and its return, faults, the end of a
// source, and SensorState's strings.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "manager.hpp"
#include "sensor_link.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"
#include "tilt/unique_fd.hpp"

#include <sys/eventfd.h>

using namespace tiltd;
using namespace std::chrono;

namespace {

settings dummy(const std::string &scenario)
{
	settings s;
	s.backend = backend_kind::dummy;
	s.dummy_scenario = scenario;
	return s;
}

// The dummy backend unpaced: reads simulated time as fast as the test likes.
backend_factory unpaced()
{
	return [](const settings &s) -> std::unique_ptr<tilt::backend> {
		auto cfg = parse_dummy_scenario(s.dummy_scenario, s.dummy_seed, s.sample_rate);
		cfg.paced = false;
		return std::make_unique<tilt::dummy_backend>(cfg);
	};
}

// A backend whose read throws: a driver error.
class failing_backend final : public tilt::backend {
public:
	[[nodiscard]] const tilt::sensor_info &info() const override { return info_; }
	[[nodiscard]] int poll_fd() const override { return -1; }
	tilt::read_status read(const tilt::sample_sink &, std::size_t) override
	{
		throw tilt::backend_error("CRC error on every frame");
	}

private:
	tilt::sensor_info info_{"adxc1501", "1", "failing", 3, true, true, 1000.0, tilt::identity3};
};

// A backend that reports a mount matrix and no samples.
class mounted_backend final : public tilt::backend {
public:
	explicit mounted_backend(const tilt::matrix3 &m) { info_.mount = m; }
	[[nodiscard]] const tilt::sensor_info &info() const override { return info_; }
	[[nodiscard]] int poll_fd() const override { return -1; }
	tilt::read_status read(const tilt::sample_sink &, std::size_t) override { return tilt::read_status::ok; }

private:
	tilt::sensor_info info_;
};

// A backend with a pollable fd (an eventfd, never readable) and a given batch
// interval: what decides how the manager wakes the link.
class pollable_backend final : public tilt::backend {
public:
	explicit pollable_backend(microseconds batch) : batch_(batch) {}
	[[nodiscard]] const tilt::sensor_info &info() const override { return info_; }
	[[nodiscard]] int poll_fd() const override { return fd_.get(); }
	[[nodiscard]] microseconds batch_interval() const override { return batch_; }
	tilt::read_status read(const tilt::sample_sink &, std::size_t) override { return tilt::read_status::ok; }

private:
	microseconds batch_;
	tilt::unique_fd fd_{::eventfd(0, EFD_CLOEXEC)};
	tilt::sensor_info info_{"adxc1501", "1", "pollable", 3, true, true, 1000.0, tilt::identity3};
};

backend_factory pollable(microseconds batch)
{
	return [batch](const settings &) -> std::unique_ptr<tilt::backend> {
		return std::make_unique<pollable_backend>(batch);
	};
}

} // namespace

TEST(TiltdSensorLink, APollableSourceIsReadOnItsBatchClockWhenItHasOne)
{
	sensor_link clocked(pollable(milliseconds(50)));
	ASSERT_TRUE(clocked.open(settings{}));
	EXPECT_EQ(clocked.wakeup(), pacing::batch_clock);
	EXPECT_EQ(clocked.batch_interval(), milliseconds(50));

	sensor_link polled(pollable(microseconds(0)));
	ASSERT_TRUE(polled.open(settings{}));
	EXPECT_EQ(polled.wakeup(), pacing::poll_fd);
	EXPECT_GE(polled.poll_fd(), 0);
}

TEST(TiltdSensorLink, SensorStateStringsAreTheDocumentedOnes)
{
	EXPECT_STREQ(to_string(sensor_state::running), "running");
	EXPECT_STREQ(to_string(sensor_state::no_sensor), "no-sensor");
	EXPECT_STREQ(to_string(sensor_state::fault), "fault");
}

TEST(TiltdSensorLink, OpensAndDeliversEverySample)
{
	sensor_link link(unpaced());
	EXPECT_EQ(link.state(), sensor_state::no_sensor);
	EXPECT_EQ(link.description(), "");
	EXPECT_EQ(link.sample_rate(), 0.0);
	ASSERT_TRUE(link.open(dummy("pitch=5")));
	EXPECT_TRUE(link.running());
	EXPECT_EQ(link.wakeup(), pacing::always_ready);
	EXPECT_EQ(link.sample_rate(), 1000.0);
	EXPECT_NE(link.description().find("adxc1501"), std::string::npos);
	std::size_t seen = 0;
	const auto r = link.read([&](const tilt::sample &) { ++seen; }, 250);
	EXPECT_EQ(r.samples, 250u);
	EXPECT_EQ(seen, 250u);
	EXPECT_FALSE(r.stopped);
	EXPECT_EQ(link.samples_total(), 250u);
	EXPECT_FALSE(link.stalled()) << "samples arrived since the link started";
	EXPECT_TRUE(link.stalled()) << "none since the previous check";
}

TEST(TiltdSensorLink, AStallShowsAsFaultUntilSamplesComeAgain)
{
	sensor_link link(unpaced());
	ASSERT_TRUE(link.open(dummy("pitch=5")));
	EXPECT_TRUE(link.mark_stalled());
	EXPECT_EQ(link.state(), sensor_state::fault) << "marked stalled just above";
	EXPECT_TRUE(link.running()) << "a stalled link stays open and is read";
	EXPECT_FALSE(link.delivering());
	EXPECT_FALSE(link.mark_stalled()) << "the same stall is not new";
	const auto r = link.read([](const tilt::sample &) {}, 5);
	EXPECT_EQ(r.samples, 5u);
	EXPECT_TRUE(r.resumed);
	EXPECT_FALSE(r.stopped);
	EXPECT_EQ(link.state(), sensor_state::running);
	EXPECT_TRUE(link.delivering());
	EXPECT_FALSE(link.read([](const tilt::sample &) {}, 5).resumed) << "only the first read after it";
	EXPECT_TRUE(link.mark_stalled()) << "a new stall";
	ASSERT_TRUE(link.reconnect(dummy("pitch=5")));
	EXPECT_EQ(link.state(), sensor_state::running) << "a reconnect starts afresh";
}

TEST(TiltdSensorLink, AFactoryThatThrowsLeavesNoSensor)
{
	sensor_link link([](const settings &) -> std::unique_ptr<tilt::backend> {
		throw tilt::backend_error("no IIO device");
	});
	EXPECT_FALSE(link.open(dummy("")));
	EXPECT_EQ(link.state(), sensor_state::no_sensor);
	EXPECT_EQ(link.backend(), nullptr);
	EXPECT_FALSE(link.reconnect(dummy(""))) << "without a backend, reconnect opens";
	std::size_t seen = 0;
	EXPECT_EQ(link.read([&](const tilt::sample &) { ++seen; }, 10).samples, 0u);
	EXPECT_EQ(seen, 0u);
}

TEST(TiltdSensorLink, DeviceLossStopsAndReconnectResumes)
{
	// The simulated device is lost after 0.5 s of sample time.
	sensor_link link(unpaced());
	ASSERT_TRUE(link.open(dummy("loss=0.5")));
	read_result r;
	std::size_t total = 0;
	for (int i = 0; i < 100 && !r.stopped; ++i) {
		r = link.read([](const tilt::sample &) {}, 100);
		total += r.samples;
	}
	ASSERT_TRUE(r.stopped);
	EXPECT_EQ(link.state(), sensor_state::no_sensor);
	EXPECT_EQ(link.sample_rate(), 0.0) << "no rate while not running";
	EXPECT_NEAR(static_cast<double>(total), 500.0, 1.0) << "0.5 s at 1 kHz before the loss";
	EXPECT_NE(link.backend(), nullptr) << "kept for reconnect";
	EXPECT_EQ(link.read([](const tilt::sample &) {}, 100).samples, 0u);
	// The simulated device comes back a moment (100 ms) after it went.
	bool back = false;
	for (int i = 0; i < 500 && !back; ++i) {
		back = link.reconnect(dummy("loss=0.5"));
		if (!back)
			std::this_thread::sleep_for(milliseconds(10));
	}
	EXPECT_TRUE(back);
	EXPECT_TRUE(link.running());
	EXPECT_GT(link.read([](const tilt::sample &) {}, 100).samples, 0u);
}

TEST(TiltdSensorLink, AReadErrorIsAFault)
{
	sensor_link link([](const settings &) -> std::unique_ptr<tilt::backend> {
		return std::make_unique<failing_backend>();
	});
	ASSERT_TRUE(link.open(dummy("")));
	const auto r = link.read([](const tilt::sample &) {}, 10);
	EXPECT_TRUE(r.stopped);
	EXPECT_EQ(link.state(), sensor_state::fault);
}

TEST(TiltdSensorLink, TheEndOfASourceStops)
{
	sensor_link link(unpaced());
	ASSERT_TRUE(link.open(dummy("duration=0.2")));
	read_result r;
	std::size_t total = 0;
	for (int i = 0; i < 100 && !r.stopped; ++i) {
		r = link.read([](const tilt::sample &) {}, 64);
		total += r.samples;
	}
	EXPECT_TRUE(r.stopped);
	EXPECT_EQ(link.state(), sensor_state::no_sensor);
	EXPECT_NEAR(static_cast<double>(total), 200.0, 1.0);
}

TEST(TiltdSensorLink, MountMatrixComesFromTheSensorInfo)
{
	const tilt::matrix3 upside_down{{{1.0, 0.0, 0.0}, {0.0, -1.0, 0.0}, {0.0, 0.0, -1.0}}};
	sensor_link link([&](const settings &) -> std::unique_ptr<tilt::backend> {
		return std::make_unique<mounted_backend>(upside_down);
	});
	EXPECT_EQ(link.mount(), tilt::identity3) << "identity without a backend";
	ASSERT_TRUE(link.open(dummy("")));
	EXPECT_EQ(link.mount(), upside_down);
}

TEST(TiltdSensorLink, AReplayIsPacedByItsRate)
{
	sensor_link link(unpaced());
	ASSERT_TRUE(link.open(dummy("")));
	// 1 kHz: 20 ms owe 20 samples, 2.5 ms then 2 (the half sample is kept).
	(void)link.owed(milliseconds(0), 4096);
	EXPECT_EQ(link.owed(milliseconds(20), 4096), 20u);
	EXPECT_EQ(link.owed(microseconds(22500), 4096), 2u);
	EXPECT_EQ(link.owed(microseconds(25000), 4096), 3u);
	EXPECT_EQ(link.owed(seconds(60), 4096), 4096u) << "at most a batch";
}
