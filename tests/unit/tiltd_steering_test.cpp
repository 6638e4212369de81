// SPDX-License-Identifier: MIT
// The dummy part turned over and heated at run time (steps=, temps=, SIGUSR1/2).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "capture_session.hpp"
#include "dummy_steering.hpp"
#include "manager.hpp"
#include "tilt/error.hpp"

using namespace tiltd;
using namespace std::chrono;

namespace {

// Unpaced, so the test reads simulated time as fast as it likes.
tilt::dummy_backend unpaced(const std::string &spec)
{
	auto cfg = parse_dummy_scenario(spec, 5, 1000.0);
	cfg.paced = false;
	return tilt::dummy_backend(cfg);
}

struct means {
	std::array<double, 3> accel{};
	double temperature = 0.0;
	double max_rate = 0.0;
};

means read_mean(tilt::dummy_backend &b, std::size_t n)
{
	means m;
	for (std::size_t i = 0; i < n; ++i)
		(void)b.read(
			[&](const tilt::sample &s) {
				for (std::size_t a = 0; a < 3; ++a)
					m.accel[a] += s.accel[a].value() / static_cast<double>(n);
				m.temperature += s.temperature.value() / static_cast<double>(n);
				m.max_rate = std::max(m.max_rate, std::abs(s.yaw_rate.value()));
			},
			1);
	return m;
}

} // namespace

TEST(TiltdSteering, StepsAndTempsAreParsed)
{
	const auto s = parse_dummy_steps("steps=level/+x/-x/angle:12.5, temps=25/85/-40");
	ASSERT_EQ(s.positions.size(), 4u);
	EXPECT_EQ(tilt::to_string(s.positions[3]), "angle:12.5");
	ASSERT_EQ(s.temperatures.size(), 3u);
	EXPECT_EQ(s.temperatures[2].value(), -40.0);

	const auto c = parse_dummy_scenario("steps=+x/-x,temps=85/25", 1, 1000.0);
	EXPECT_NEAR(c.start.pitch.value(), 90.0, 1e-9) << "the part starts at the first step";
	EXPECT_EQ(c.temperature.value(), 85.0);
	EXPECT_TRUE(parse_dummy_steps("pitch=3").positions.empty());
}

TEST(TiltdSteering, BadStepsAreNamed)
{
	for (const char *spec : {"steps=+x/sideways", "steps=+x//-x", "steps=", "temps=hot",
				 "steps=+x,pitch=3", "gravity=1:0:0,steps=+x", "temps=25/85,temp=40",
				 "steps=level,demo"})
		EXPECT_THROW((void)parse_dummy_scenario(spec, 1, 1000.0), tilt::backend_error) << spec;
}

TEST(TiltdSteering, EveryPositionIsReachedByItsOrientation)
{
	for (const char *name : {"level", "+x", "-x", "+y", "-y", "+z", "-z", "angle:-30", "angle:12.5"}) {
		const auto p = tilt::parse_position(name);
		const auto g = tilt::gravity_in_sensor_frame(orientation_of(p));
		const auto e = p.expected();
		for (std::size_t a = 0; a < 3; ++a)
			EXPECT_NEAR(g[a].value(), e[a].value(), 1e-12) << name << " axis " << a;
	}
}

TEST(TiltdSteering, NextPositionTurnsThePartWithMotionThenHolds)
{
	auto b = unpaced("steps=level/+x/-x");
	dummy_steering steer(parse_dummy_steps("steps=level/+x/-x"));
	const auto level = read_mean(b, 500);
	EXPECT_NEAR(level.accel[2], 1.0, 0.1);
	const auto before = b.true_accel_at(milliseconds(100));

	EXPECT_EQ(steer.next_position(b), "+x (step 2 of 3)");
	const auto turning = read_mean(b, 400);
	EXPECT_GT(turning.max_rate, 2.0) << "a turn by hand shows on the gyro: captures see motion";
	const auto up = read_mean(b, 500);
	EXPECT_NEAR(up.accel[0], 1.0, 0.1);
	EXPECT_NEAR(up.accel[2], 0.0, 0.1);
	EXPECT_LT(up.max_rate, 2.0) << "still after the turn";
	EXPECT_EQ(b.true_accel_at(milliseconds(100)), before) << "the past is not rewritten";

	(void)steer.next_position(b);
	(void)read_mean(b, 400);
	EXPECT_NEAR(read_mean(b, 500).accel[0], -1.0, 0.1);
	EXPECT_EQ(steer.next_position(b), "level (step 1 of 3)") << "the steps cycle";
	(void)read_mean(b, 400);
	EXPECT_NEAR(read_mean(b, 500).accel[2], 1.0, 0.1);
}

TEST(TiltdSteering, ACaptureStartedDuringTheTurnWaitsForStillness)
{
	auto b = unpaced("steps=level/-y");
	dummy_steering steer(parse_dummy_steps("steps=level/-y"));
	(void)read_mean(b, 200);
	(void)steer.next_position(b);
	capture_session c(b.info(), tilt::parse_position("-y"), 300, {}, seconds(10), milliseconds(100));
	capture_step st;
	std::size_t fed = 0;
	while (!st.finished && fed < 5000) {
		(void)b.read([&](const tilt::sample &s) { st = c.push(s, s.time); }, 1);
		++fed;
	}
	ASSERT_EQ(c.state(), tilt::capture_state::done);
	EXPECT_GT(fed, 700u) << "the 400 ms turn and its settling are not averaged";
	EXPECT_NEAR(c.result().mean[1].value(), -1.0, 0.05);
	EXPECT_NEAR(c.result().mean[2].value(), 0.0, 0.05);
}

TEST(TiltdSteering, NextTemperatureRampsThenHolds)
{
	auto b = unpaced("temps=25/85");
	dummy_steering steer(parse_dummy_steps("temps=25/85"));
	EXPECT_FALSE(steer.has_positions());
	EXPECT_NEAR(read_mean(b, 200).temperature, 25.0, 1.5);
	EXPECT_EQ(steer.next_temperature(b), "85 °C (step 2 of 2)");
	const auto ramp = read_mean(b, 1500);
	EXPECT_GT(ramp.temperature, 40.0);
	EXPECT_LT(ramp.temperature, 70.0) << "a ramp, not a jump";
	EXPECT_NEAR(read_mean(b, 500).temperature, 85.0, 1.5);
	EXPECT_NEAR(read_mean(b, 500).temperature, 85.0, 1.5) << "and it holds";
	EXPECT_NEAR(b.temperature_at(milliseconds(100)).value(), 25.0, 1e-9);
}

TEST(TiltdSteering, WithoutStepsNothingMoves)
{
	auto b = unpaced("pitch=3");
	dummy_steering steer(parse_dummy_steps("pitch=3"));
	const auto before = b.config().scenario.size();
	EXPECT_NE(steer.next_position(b).find("no steps="), std::string::npos);
	EXPECT_NE(steer.next_temperature(b).find("no temps="), std::string::npos);
	EXPECT_EQ(b.config().scenario.size(), before);
}
