// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>

#include <poll.h>

#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"

using namespace tilt;
using namespace std::chrono_literals;

namespace {

std::vector<sample> take(backend &b, std::size_t n, read_status *st = nullptr)
{
	std::vector<sample> out;
	const auto r = b.read([&](const sample &s) { out.push_back(s); }, n);
	if (st)
		*st = r;
	return out;
}

dummy_config ideal_config()
{
	dummy_config cfg;
	cfg.errors = error_model::ideal();
	return cfg;
}

double deg_of(double x)
{
	return std::asin(x) * 180.0 / std::numbers::pi;
}

} // namespace

TEST(DummyBackend, DescribesTheSimulatedPart)
{
	dummy_config cfg;
	cfg.accel_axes = 2;
	cfg.seed = 12;
	cfg.sample_rate_hz = 500.0;
	dummy_backend b(cfg);
	EXPECT_EQ(b.info().model, "adxc1500");
	EXPECT_EQ(b.info().serial, "sim-000000000000000c");
	EXPECT_EQ(b.info().accel_axes, 2u);
	EXPECT_EQ(b.info().sample_rate_hz, 500.0);
	EXPECT_EQ(b.poll_fd(), -1);
	const auto s = take(b, 3);
	ASSERT_EQ(s.size(), 3u);
	EXPECT_EQ(s[2].accel_axes, 2u);
	EXPECT_EQ(s[2].accel[2].value(), 0.0);
	EXPECT_EQ(s[1].time, 2ms);

	cfg.sample_rate_hz = 0.0;
	EXPECT_THROW(dummy_backend{cfg}, backend_error);
}

TEST(DummyBackend, SameSeedSameSamplesWhateverTheChunking)
{
	dummy_config cfg;
	cfg.seed = 99;
	cfg.scenario = demo_scenario();
	dummy_backend a(cfg), b(cfg);
	std::vector<sample> sa = take(a, 3000), sb;
	while (sb.size() < 3000) {
		auto part = take(b, 7);
		sb.insert(sb.end(), part.begin(), part.end());
	}
	ASSERT_EQ(sa.size(), 3000u);
	sb.resize(3000);
	for (std::size_t k = 0; k < sa.size(); ++k) {
		ASSERT_EQ(sa[k].accel, sb[k].accel) << k;
		ASSERT_EQ(sa[k].yaw_rate, sb[k].yaw_rate) << k;
	}
	cfg.seed = 100;
	dummy_backend c(cfg);
	EXPECT_NE(take(c, 1)[0].accel, sa[0].accel);
}

TEST(DummyBackend, TimestampsHaveExactSpacing)
{
	dummy_config cfg;
	cfg.sample_rate_hz = 3.0; // a period that is no whole number of ns
	dummy_backend b(cfg);
	const auto s = take(b, 30001);
	ASSERT_EQ(s.size(), 30001u);
	EXPECT_EQ(s[0].time, 0ns);
	EXPECT_EQ(s[1].time, 333333333ns);
	EXPECT_EQ(s[3].time, 1s);
	EXPECT_EQ(s[30000].time, 10000s);
}

TEST(DummyBackend, ScenarioHoldsAndRampsTheOrientation)
{
	dummy_config cfg = ideal_config();
	cfg.start = {degrees(0.0), degrees(0.0)};
	cfg.scenario = {scenario_segment::hold(1s, {}),
			scenario_segment::ramp(2s, {degrees(20.0), degrees(0.0)}),
			scenario_segment::ramp(0s, {degrees(-10.0), degrees(30.0)})};
	cfg.duration = 4s;
	dummy_backend b(cfg);
	read_status st{};
	const auto s = take(b, 10000, &st);
	EXPECT_EQ(st, read_status::end_of_data);
	ASSERT_EQ(s.size(), 4000u);
	EXPECT_NEAR(s[500].accel[0].value(), 0.0, 1e-12);
	EXPECT_NEAR(s[500].accel[2].value(), 1.0, 1e-12);
	EXPECT_NEAR(deg_of(s[2000].accel[0].value()), 10.0, 1e-9); // half way up the ramp
	EXPECT_NEAR(deg_of(s[2999].accel[0].value()), 20.0 * 1999.0 / 2000.0, 1e-9);
	// The zero-length segment is a step; the last orientation is then held.
	const auto last = s[3999];
	const double th = -10.0 * std::numbers::pi / 180.0, ph = 30.0 * std::numbers::pi / 180.0;
	EXPECT_NEAR(last.accel[0].value(), std::sin(th), 1e-12);
	EXPECT_NEAR(last.accel[1].value(), std::cos(th) * std::sin(ph), 1e-12);
	EXPECT_NEAR(last.accel[2].value(), std::cos(th) * std::cos(ph), 1e-12);
	EXPECT_NEAR(b.orientation_at(10s).pitch.value(), -10.0, 1e-12);
}

TEST(DummyBackend, GravityVectorTemperatureRampVibrationAndMotion)
{
	dummy_config cfg = ideal_config();
	cfg.gravity = std::array{g_force(-1.0), g_force(0.0), g_force(0.0)};
	cfg.temperature = celsius(20.0);
	cfg.temperature_ramp_c_per_min = 30.0;
	cfg.vib = {{g_force(0.0), g_force(0.0), g_force(0.1)}, 10.0};
	scenario_segment drive = scenario_segment::hold(1s, {});
	drive.mot = {deg_per_s(15.0), {g_force(0.2), g_force(0.0), g_force(0.0)}};
	cfg.scenario = {scenario_segment::hold(1s, {}), drive};
	dummy_backend b(cfg);
	const auto s = take(b, 5001);
	ASSERT_EQ(s.size(), 5001u);
	EXPECT_DOUBLE_EQ(s[0].accel[0].value(), -1.0);
	EXPECT_NEAR(s[25].accel[2].value(), 0.1, 1e-12); // a quarter period of 10 Hz
	EXPECT_NEAR(s[75].accel[2].value(), -0.1, 1e-12);
	EXPECT_EQ(s[999].yaw_rate.value(), 0.0);
	EXPECT_DOUBLE_EQ(s[1500].yaw_rate.value(), 15.0);
	EXPECT_NEAR(s[1500].accel[0].value(), -0.8, 1e-12);
	EXPECT_DOUBLE_EQ(s[5000].accel[0].value(), -1.0); // the drive is over
	EXPECT_NEAR(s[2000].temperature.value(), 21.0, 1e-9);

	// Held within the part's range.
	cfg.temperature_ramp_c_per_min = 1000.0;
	dummy_backend hot(cfg);
	EXPECT_EQ(hot.temperature_at(60s).value(), 105.0);
}

// With the default error model the samples carry the part's errors: their mean is
// the part's expected reading and their scatter the Table 1 noise.
TEST(DummyBackend, SamplesCarryTheDrawnPartErrors)
{
	dummy_config cfg;
	cfg.seed = 5;
	cfg.start = {degrees(15.0), degrees(0.0)};
	dummy_backend b(cfg);
	const auto s = take(b, 20000);
	double sum = 0.0, sq = 0.0;
	for (const auto &x : s) {
		sum += x.accel[0].value();
		sq += x.accel[0].value() * x.accel[0].value();
	}
	const double mean = sum / static_cast<double>(s.size());
	const double rms = std::sqrt(sq / static_cast<double>(s.size()) - mean * mean);
	const double truth = b.simulated_part()
				     .expected(0, gravity_in_sensor_frame(cfg.start), celsius(25), 10s)
				     .value();
	EXPECT_NEAR(mean, truth, 0.15e-3);
	EXPECT_NEAR(rms, 4e-3, 0.1e-3);
	// The drawn errors are there: the mean is off the ideal part's reading by
	// far more than its own noise (4 mg / sqrt(N)), and by no more than the
	// specified limits allow at 25 °C, just after calibration: offset 15 mg plus
	// 3 % of the 0.26 g on the axis, plus the 2 mg of nonlinearity and margin.
	const double ideal = std::sin(15.0 * std::numbers::pi / 180.0);
	const double noise_of_mean = 4e-3 / std::sqrt(static_cast<double>(s.size()));
	EXPECT_GT(std::abs(mean - ideal), 20.0 * noise_of_mean);
	EXPECT_LT(std::abs(mean - ideal), 15e-3 + 0.03 * ideal + 2e-3);
}

TEST(DummyBackend, DeviceLossAndReconnect)
{
	dummy_config cfg = ideal_config();
	cfg.device_loss_at = 500ms;
	cfg.reconnect_after = 30ms;
	dummy_backend b(cfg);
	read_status st{};
	auto s = take(b, 2000, &st);
	EXPECT_EQ(st, read_status::device_lost);
	ASSERT_EQ(s.size(), 500u); // everything before the loss was delivered
	EXPECT_EQ(take(b, 10, &st).size(), 0u);
	EXPECT_EQ(st, read_status::device_lost);
	EXPECT_FALSE(b.reconnect());
	std::this_thread::sleep_for(40ms);
	EXPECT_TRUE(b.reconnect());
	s = take(b, 10, &st);
	EXPECT_EQ(st, read_status::ok);
	ASSERT_EQ(s.size(), 10u);
	EXPECT_EQ(s[0].time, 500ms); // unpaced: the timeline continues
}

TEST(DummyBackend, PacedFollowsRealTime)
{
	dummy_config cfg;
	cfg.seed = 8;
	cfg.paced = true;
	cfg.tick = 10ms;
	const auto before = std::chrono::steady_clock::now();
	dummy_backend b(cfg);
	const auto after = std::chrono::steady_clock::now();
	ASSERT_GE(b.poll_fd(), 0);

	pollfd p{b.poll_fd(), POLLIN, 0};
	ASSERT_EQ(::poll(&p, 1, 1000), 1); // the timer ticks
	std::this_thread::sleep_for(100ms);
	const auto t0 = std::chrono::steady_clock::now();
	const auto s = take(b, 100000);
	const auto t1 = std::chrono::steady_clock::now();

	// As many samples as real time produced between start and the read: no more,
	// no fewer (at 1 kHz one per ms, plus sample 0).
	const auto ms = [](auto d) {
		return std::chrono::duration_cast<std::chrono::duration<double, std::milli>>(d).count();
	};
	EXPECT_GE(static_cast<double>(s.size()), std::floor(ms(t0 - after)) + 1.0 - 1e-9);
	EXPECT_LE(static_cast<double>(s.size()), std::floor(ms(t1 - before)) + 1.0 + 1e-9);
	for (std::size_t k = 0; k < s.size(); ++k)
		ASSERT_EQ(s[k].time, std::chrono::milliseconds(k));

	// The values are those of the unpaced simulation of the same config.
	cfg.paced = false;
	dummy_backend u(cfg);
	const auto su = take(u, s.size());
	for (std::size_t k = 0; k < s.size(); ++k)
		ASSERT_EQ(s[k].accel, su[k].accel);

	// A read clears POLLIN until the next tick (retried: a tick may land between).
	bool cleared = false;
	for (int k = 0; k < 5 && !cleared; ++k) {
		(void)take(b, 100000);
		p.revents = 0;
		cleared = ::poll(&p, 1, 0) == 0;
	}
	EXPECT_TRUE(cleared);
}

TEST(DummyBackend, BoundedPacedRunEnds)
{
	dummy_config cfg = ideal_config();
	cfg.paced = true;
	cfg.duration = 30ms;
	dummy_backend b(cfg);
	std::size_t n = 0;
	read_status st = read_status::ok;
	const auto deadline = std::chrono::steady_clock::now() + 5s;
	while (st == read_status::ok && std::chrono::steady_clock::now() < deadline) {
		pollfd p{b.poll_fd(), POLLIN, 0};
		(void)::poll(&p, 1, 100);
		st = b.read([&](const sample &) { ++n; }, 1000);
	}
	EXPECT_EQ(st, read_status::end_of_data);
	EXPECT_EQ(n, 30u);
}

TEST(DummyBackend, DemoScenarioIsShortAndMoves)
{
	const auto sc = demo_scenario();
	EXPECT_GE(scenario_length(sc), 8s);
	EXPECT_LE(scenario_length(sc), 20s);
	dummy_config cfg = ideal_config();
	cfg.scenario = sc;
	dummy_backend b(cfg);
	double max_pitch = 0.0, max_yaw = 0.0;
	for (auto t = 0ms; t < scenario_length(sc); t += 10ms) {
		max_pitch = std::max(max_pitch, b.orientation_at(t).pitch.value());
		max_yaw = std::max(max_yaw, b.true_yaw_rate_at(t).value());
	}
	EXPECT_NEAR(max_pitch, 5.0, 1e-9);
	EXPECT_GT(max_yaw, 0.0);
}

// One part, several captures: the noise seed alone changes the noise, not the part.
TEST(DummyBackend, NoiseSeedGivesIndependentNoiseOfOnePart)
{
	dummy_config cfg;
	cfg.seed = 5;
	dummy_backend plain(cfg);
	const auto a = take(plain, 4000);
	// The default is the seed-derived stream: existing results do not move.
	cfg.noise_seed = 5 ^ 0x6a09e667f3bcc909ull;
	dummy_backend same(cfg);
	const auto b = take(same, 4000);
	cfg.noise_seed = 77;
	dummy_backend other(cfg);
	const auto c = take(other, 4000);
	EXPECT_EQ(plain.simulated_part().axis[0].offset, other.simulated_part().axis[0].offset);
	EXPECT_EQ(plain.simulated_part().serial, other.simulated_part().serial);
	double mean_a = 0.0, mean_c = 0.0, cross = 0.0, sq = 0.0;
	std::size_t equal = 0;
	for (std::size_t k = 0; k < a.size(); ++k) {
		EXPECT_EQ(a[k].accel, b[k].accel);
		equal += a[k].accel[0] == c[k].accel[0] ? 1 : 0;
		mean_a += a[k].accel[0].value();
		mean_c += c[k].accel[0].value();
	}
	mean_a /= static_cast<double>(a.size());
	mean_c /= static_cast<double>(c.size());
	for (std::size_t k = 0; k < a.size(); ++k) {
		cross += (a[k].accel[0].value() - mean_a) * (c[k].accel[0].value() - mean_c);
		sq += (a[k].accel[0].value() - mean_a) * (a[k].accel[0].value() - mean_a);
	}
	// Same part: the means agree within the noise of two 4000-sample means
	// (4 mg / √2000 ≈ 0.09 mg, 5σ); independent noise: no correlation.
	EXPECT_NEAR(mean_a, mean_c, 0.45e-3);
	EXPECT_LT(std::fabs(cross / sq), 0.08);
	EXPECT_LT(equal, a.size() / 10);
}

// A given part and its age: the corner part after its ageing time reads its
// offset, parabola and ageing drift at once.
TEST(DummyBackend, CustomPartAndAge)
{
	error_model m;
	m.quantize = false;
	dummy_config cfg;
	cfg.accel_axes = 3;
	cfg.custom_part = make_corner_part(m, {1, -1, 0}, 2);
	cfg.temperature = celsius(105);
	cfg.age = std::chrono::duration_cast<std::chrono::nanoseconds>(m.ageing_time);
	dummy_backend b(cfg);
	EXPECT_EQ(b.info().accel_axes, 2u);
	EXPECT_EQ(b.info().model, "adxc1500");
	const auto s = take(b, 10);
	for (const auto &x : s) {
		EXPECT_NEAR(x.accel[0].value(), 0.065, 1e-12);
		EXPECT_NEAR(x.accel[1].value(), -0.065, 1e-12);
		EXPECT_NEAR(x.temperature.value(), 105.0, 1e-12);
	}
	cfg.age = {};
	dummy_backend fresh(cfg);
	EXPECT_NEAR(take(fresh, 1)[0].accel[0].value(), 0.055, 1e-12);
}
