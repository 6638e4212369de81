// SPDX-License-Identifier: MIT
// tiltd's offset tracking service: its state in the state directory across
// restarts, a foreign or damaged file moved aside (never used, never lost), a new
// calibration starting afresh, and "off" doing nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "offset_tracking.hpp"
#include "temp_dir.hpp"
#include "tilt/error.hpp"
#include "tilt/part_model.hpp"

using namespace tilt;
using tiltd::offset_tracking_service;

namespace {

calibration zero_calibration(double offset_z = 0.0)
{
	calibration c;
	c.model = "adxc1501";
	c.serial = "4711";
	c.steps = step_zero;
	c.axis[2].offset.c = offset_z == 0.0 ? 1e-4 : offset_z;
	c.created = "2024-05-01T00:00:00Z";
	return c;
}

// Parkings at varied slopes with a known offset, driving between them.
void drive(offset_tracking_service &svc, pipeline &p, int parkings, std::uint64_t seed)
{
	noise_generator rng(seed);
	const std::array<double, 3> offset{0.006, -0.004, 0.008};
	std::int64_t t_ns = 0;
	// One more drive than parkings: the last parking ends with motion too.
	for (int k = 0; k <= parkings; ++k) {
		const double pitch = rng.uniform(-0.17, 0.17), roll = rng.uniform(-0.17, 0.17);
		const std::array<double, 3> g{std::sin(pitch), -std::cos(pitch) * std::sin(roll),
					      std::cos(pitch) * std::cos(roll) + 1e-4};
		for (int n = 0; n < (k < parkings ? 4500 : 500); ++n) {
			const double vib = n < 500 ? 0.3 : 0.004;
			sample s;
			t_ns += 1000000;
			s.time = std::chrono::nanoseconds(t_ns);
			for (std::size_t i = 0; i < 3; ++i)
				s.accel[i] = g_force(g[i] + offset[i] + vib * rng.gaussian());
			s.temperature = celsius(22.0);
			p.push(s);
			svc.on_sample(s, p);
		}
	}
}

} // namespace

TEST(TiltdOffsetTracking, StateSurvivesARestart)
{
	temp_dir dir;
	const auto cal = zero_calibration();
	pipeline p({}, cal);
	offset_tracking_service svc;
	svc.start(true, dir.path(), "adxc1501", "4711", cal, p);
	drive(svc, p, 12, 1);
	const auto st = svc.status(celsius(22.0));
	EXPECT_EQ(st.state, "tracking");
	EXPECT_EQ(st.periods_used, 12u);
	EXPECT_NEAR(st.correction_mg[0], 6.0, 0.5);
	EXPECT_NEAR(st.correction_mg[2], 8.0, 0.5);
	ASSERT_TRUE(std::filesystem::exists(dir / "offset_tracker.json"));

	pipeline q({}, cal);
	offset_tracking_service again;
	again.start(true, dir.path(), "adxc1501", "4711", cal, q);
	const auto back = again.status(celsius(22.0));
	EXPECT_EQ(back.periods_used, 12u);
	EXPECT_EQ(back.correction_mg, st.correction_mg);
	EXPECT_EQ(q.offset_correction().at(celsius(22.0)), p.offset_correction().at(celsius(22.0)));
}

TEST(TiltdOffsetTracking, AForeignStateIsMovedAsideNotUsed)
{
	temp_dir dir;
	const auto cal = zero_calibration();
	{
		pipeline p({}, cal);
		offset_tracking_service svc;
		svc.start(true, dir.path(), "adxc1501", "4711", cal, p);
		drive(svc, p, 10, 2);
	}
	auto other = cal;
	other.serial = "4712";
	pipeline p({}, other);
	offset_tracking_service svc;
	svc.start(true, dir.path(), "adxc1501", "4712", other, p);
	EXPECT_EQ(svc.status(celsius(22.0)).periods_seen, 0u);
	EXPECT_TRUE(std::filesystem::exists(dir / "offset_tracker.json.refused"));
	EXPECT_FALSE(std::filesystem::exists(dir / "offset_tracker.json"));
	std::ofstream(dir / "offset_tracker.json") << "{ damaged";
	offset_tracking_service svc2;
	svc2.start(true, dir.path(), "adxc1501", "4712", other, p);
	EXPECT_EQ(svc2.status(celsius(22.0)).state, "tracking");
	EXPECT_FALSE(std::filesystem::exists(dir / "offset_tracker.json"));
	EXPECT_TRUE(std::filesystem::exists(dir / "offset_tracker.json.refused")); // the first kept
	EXPECT_TRUE(std::filesystem::exists(dir / "offset_tracker.json.refused.1"));
}

TEST(TiltdOffsetTracking, ANewCalibrationAndResetStartAfresh)
{
	temp_dir dir;
	const auto cal = zero_calibration();
	pipeline p({}, cal);
	offset_tracking_service svc;
	svc.start(true, dir.path(), "adxc1501", "4711", cal, p);
	drive(svc, p, 10, 3);
	EXPECT_EQ(svc.status(celsius(22.0)).periods_seen, 10u);
	svc.on_new_calibration(zero_calibration(2e-4), p);
	EXPECT_EQ(svc.status(celsius(22.0)).periods_seen, 0u);
	EXPECT_FALSE(p.offset_correction().at(celsius(22.0))[2].tracked);
	drive(svc, p, 9, 4);
	EXPECT_EQ(svc.status(celsius(22.0)).periods_seen, 9u);
	svc.reset(p);
	EXPECT_EQ(svc.status(celsius(22.0)).periods_seen, 0u);
	offset_tracking_service again;
	again.start(true, dir.path(), "adxc1501", "4711", zero_calibration(2e-4), p);
	EXPECT_EQ(again.status(celsius(22.0)).periods_seen, 0u); // the reset was saved
}

// A reset whose empty state cannot be saved (here: a directory where the file
// goes; a read-only state directory in tests/reliability/full_disk_test.sh)
// throws and forgets nothing: periods, correction and the file stay.
TEST(TiltdOffsetTracking, AResetThatCannotBeSavedForgetsNothing)
{
	temp_dir dir;
	const auto cal = zero_calibration();
	pipeline p({}, cal);
	offset_tracking_service svc;
	svc.start(true, dir.path(), "adxc1501", "4711", cal, p);
	drive(svc, p, 8, 5);
	const auto before = svc.status(celsius(22.0));
	ASSERT_EQ(before.periods_seen, 8u);
	const auto correction = p.offset_correction().at(celsius(22.0));
	ASSERT_TRUE(correction[2].tracked);
	std::filesystem::remove(dir / "offset_tracker.json");
	std::filesystem::create_directories(dir / "offset_tracker.json" / "in-the-way");

	EXPECT_THROW(svc.reset(p), tilt::store_error);
	const auto after = svc.status(celsius(22.0));
	EXPECT_EQ(after.periods_seen, before.periods_seen);
	EXPECT_EQ(after.correction_mg, before.correction_mg);
	EXPECT_EQ(p.offset_correction().at(celsius(22.0))[2].offset.value(), correction[2].offset.value());
	EXPECT_TRUE(std::filesystem::is_directory(dir / "offset_tracker.json"));
}

TEST(TiltdOffsetTracking, OffOrUncalibratedTracksNothing)
{
	temp_dir dir;
	const auto cal = zero_calibration();
	pipeline p({}, cal);
	offset_tracking_service off;
	off.start(false, dir.path(), "adxc1501", "4711", cal, p);
	drive(off, p, 10, 5);
	EXPECT_EQ(off.status(celsius(22.0)).state, "off");
	EXPECT_FALSE(std::filesystem::exists(dir / "offset_tracker.json"));
	offset_tracking_service uncal;
	uncal.start(true, dir.path(), "adxc1501", "4711", calibration{}, p);
	EXPECT_EQ(uncal.status(celsius(22.0)).state, "idle: uncalibrated");
	EXPECT_EQ(uncal.status(celsius(22.0)).uncertainty_mg[0], 10.0);
}
