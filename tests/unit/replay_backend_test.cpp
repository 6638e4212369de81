// SPDX-License-Identifier: MIT
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "tilt/capture_file.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"
#include "tilt/replay_backend.hpp"

using namespace tilt;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

class temp_file {
public:
	explicit temp_file(const std::string &tag)
		: path_(fs::temp_directory_path() /
			("tilt-replay-" + tag + "-" + std::to_string(::getpid()) + ".csv"))
	{
	}
	~temp_file() { fs::remove(path_); }
	[[nodiscard]] const fs::path &path() const { return path_; }
	void write(const std::string &text) const { std::ofstream(path_) << text; }

private:
	fs::path path_;
};

std::vector<sample> drain(backend &b, std::size_t chunk, read_status &last)
{
	std::vector<sample> out;
	for (;;) {
		last = b.read([&](const sample &s) { out.push_back(s); }, chunk);
		if (last != read_status::ok)
			return out;
	}
}

} // namespace

// A simulated capture written by the writer replays sample for sample.
TEST(ReplayBackend, ReplaysASimulatedCaptureExactly)
{
	dummy_config cfg;
	cfg.seed = 3;
	cfg.duration = 1500ms;
	cfg.scenario = {scenario_segment::ramp(1s, {degrees(10.0), degrees(-5.0)})};
	dummy_backend sim(cfg);
	read_status st{};
	const auto original = drain(sim, 64, st);
	ASSERT_EQ(st, read_status::end_of_data);
	ASSERT_EQ(original.size(), 1500u);

	temp_file f("exact");
	{
		capture_writer w(f.path(), {sim.info().model, sim.info().serial, "ramp", 1000.0, {}});
		for (const auto &s : original)
			w.write(s);
		w.close();
	}

	replay_backend replay(f.path());
	EXPECT_EQ(replay.poll_fd(), -1);
	EXPECT_EQ(replay.info().model, "adxc1501");
	EXPECT_EQ(replay.info().serial, sim.info().serial);
	EXPECT_EQ(replay.info().accel_axes, 3u);
	EXPECT_EQ(replay.info().sample_rate_hz, 1000.0);
	EXPECT_THAT(replay.info().description, HasSubstr(f.path().string()));
	EXPECT_EQ(replay.metadata().position, "ramp");

	const auto back = drain(replay, 100, st);
	EXPECT_EQ(st, read_status::end_of_data);
	ASSERT_EQ(back.size(), original.size());
	for (std::size_t k = 0; k < back.size(); ++k) {
		EXPECT_EQ(back[k].time, original[k].time);
		EXPECT_EQ(back[k].accel, original[k].accel);
		EXPECT_EQ(back[k].yaw_rate, original[k].yaw_rate);
		EXPECT_EQ(back[k].temperature, original[k].temperature);
	}
	// Exhausted stays exhausted.
	std::size_t more = 0;
	EXPECT_EQ(replay.read([&](const sample &) { ++more; }, 10), read_status::end_of_data);
	EXPECT_EQ(more, 0u);
}

TEST(ReplayBackend, RespectsMaxSamplesAndGuessesTheRate)
{
	temp_file f("rate");
	f.write("time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n"
		"0.000,0.1,0.2,,0,25\n0.004,0.1,0.2,,0,25\n0.008,0.1,0.2,,0,25\n");
	replay_backend replay(f.path());
	// No '# model=' line: unknown, "" as for every reader and writer.
	EXPECT_EQ(replay.info().model, "");
	EXPECT_EQ(replay.info().serial, "");
	EXPECT_EQ(replay.info().accel_axes, 2u);
	EXPECT_DOUBLE_EQ(replay.info().sample_rate_hz, 250.0);

	std::vector<sample> got;
	auto sink = [&](const sample &s) { got.push_back(s); };
	EXPECT_EQ(replay.read(sink, 2), read_status::ok);
	EXPECT_EQ(got.size(), 2u);
	EXPECT_EQ(replay.read(sink, 0), read_status::ok);
	EXPECT_EQ(got.size(), 2u);
	EXPECT_EQ(replay.read(sink, 5), read_status::end_of_data);
	ASSERT_EQ(got.size(), 3u);
	EXPECT_EQ(got[0].time, 0ms);
	EXPECT_EQ(got[1].time, 4ms);
	EXPECT_EQ(got[2].time, 8ms);
	EXPECT_EQ(got[2].accel_axes, 2u);
}

TEST(ReplayBackend, HeaderOnlyFileIsAtItsEnd)
{
	temp_file f("empty");
	f.write("# model=adxc1500\ntime_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n");
	replay_backend replay(f.path());
	EXPECT_EQ(replay.info().sample_rate_hz, 0.0);
	std::size_t n = 0;
	EXPECT_EQ(replay.read([&](const sample &) { ++n; }, 10), read_status::end_of_data);
	EXPECT_EQ(n, 0u);
}

TEST(ReplayBackend, MalformedFilesAreReportedWithTheirPlace)
{
	temp_file f("bad");
	f.write("time_s,accel_x_g,accel_y_g\n");
	try {
		replay_backend r(f.path());
		FAIL() << "a file without all columns was replayed";
	} catch (const csv_error &e) {
		EXPECT_THAT(e.what(), HasSubstr(f.path().string() + ":1: missing column 'accel_z_g'"));
	}

	f.write("time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n"
		"0.000,0.1,0.2,1,0,25\n0.001,0.1,0.2,1,0,25\n0.002,0.1,0.2,1,0,25\n"
		"0.003,0.1,oops,1,0,25\n");
	replay_backend replay(f.path());
	std::size_t n = 0;
	try {
		while (replay.read([&](const sample &) { ++n; }, 1) == read_status::ok) {
		}
		FAIL() << "a garbage row was replayed";
	} catch (const csv_error &e) {
		EXPECT_THAT(e.what(), HasSubstr(":5: column 3 (accel_y_g): expected a number"));
	}
	EXPECT_EQ(n, 3u); // every good row before it was delivered
}
