// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "synthetic_part.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/error.hpp"
#include "tilt/mount.hpp"
#include "tilt/offset_tracker.hpp"
#include "tilt/pipeline.hpp"

using namespace tilt;
using namespace std::chrono_literals;

namespace {

double rad(double d) { return d * std::numbers::pi / 180; }

// The specific force of a vehicle at rest with this pitch and roll.
std::array<g_force, 3> at_attitude(double pitch, double roll)
{
	return {g_force(std::sin(rad(pitch))), g_force(std::cos(rad(pitch)) * std::sin(rad(roll))),
		g_force(std::cos(rad(pitch)) * std::cos(rad(roll)))};
}

struct bench {
	test::synthetic_part part;
	std::mt19937_64 rng{99};
	std::chrono::nanoseconds t{};

	sample read(const std::array<g_force, 3> &e, double temp, double rate = 0.0)
	{
		std::normal_distribution<double> n(0.0, part.noise_rms);
		sample s;
		s.time = t;
		t += 1ms;
		s.accel_axes = part.truth.accel_axes;
		s.accel = part.raw(e, celsius(temp));
		for (unsigned i = 0; i < s.accel_axes; ++i)
			s.accel[i] += g_force(n(rng));
		s.temperature = celsius(temp);
		s.yaw_rate = deg_per_s(rate);
		return s;
	}

	calibration calibrate_part()
	{
		std::vector<capture_result> caps;
		for (double temp : {-40.0, 25.0, 85.0})
			for (const char *w : {"+x", "-x", "+y", "-y", "level", "-z"})
				caps.push_back(part.capture(parse_position(w), celsius(temp)));
		for (const char *w : {"angle:-60", "angle:-30", "angle:30", "angle:60"})
			caps.push_back(part.capture(parse_position(w), celsius(25)));
		calibrate_options opt;
		opt.accel_axes = part.truth.accel_axes;
		return calibrate(caps, opt);
	}
};

} // namespace

TEST(Pipeline, CachedAffineMatchesCalibrationApply)
{
	bench b;
	b.part.truth = test::awkward_truth(true, true, true);
	const auto cal = b.calibrate_part();
	pipeline_config cfg;
	cfg.average_n = 1;
	pipeline p(cfg, cal);
	for (double temp : {-30.0, 25.0, 60.0}) {
		const auto s = b.read(at_attitude(12, -7), temp);
		p.push(s);
		const auto want = cal.apply(s.accel, s.temperature);
		const auto got = p.mean_accel();
		for (std::size_t i = 0; i < 3; ++i)
			EXPECT_NEAR(got[i].value(), want[i].value(), 1e-13);
	}
}

TEST(Pipeline, EndToEndCalibratedAnglesAndAccuracy)
{
	bench b;
	b.part.truth = test::awkward_truth(true, true, true);
	b.part.noise_rms = 0.004;
	pipeline_config cfg;
	cfg.average_n = 100;
	pipeline raw(cfg);
	pipeline p(cfg, b.calibrate_part());
	for (double temp : {-20.0, 25.0, 70.0}) {
		p.reset();
		raw.reset();
		bool ready = false;
		for (int i = 0; i < 300; ++i) {
			const auto s = b.read(at_attitude(8, -4), temp);
			ready = p.push(s);
			raw.push(s);
		}
		EXPECT_TRUE(ready);
		const auto r = p.current_reading();
		EXPECT_TRUE(r.stationary);
		EXPECT_EQ(r.averaged, 100u);
		EXPECT_NEAR(r.pitch.value(), 8.0, 0.05) << temp;
		EXPECT_NEAR(r.roll.value(), -4.0, 0.05) << temp;
		EXPECT_NEAR(r.noise_rms.value(), 4.0, 1.0);
		EXPECT_EQ(r.temperature, celsius(temp));
		EXPECT_EQ(r.time, b.t - 1ms);
		// The estimate covers the actual error, and is far tighter than uncalibrated.
		const auto u = raw.current_reading();
		EXPECT_GT(std::fabs(u.pitch.value() - 8.0) + std::fabs(u.roll.value() + 4.0), 0.3);
		EXPECT_GT(r.accuracy.value(), std::fabs(r.pitch.value() - 8.0));
		EXPECT_LT(r.accuracy.value(), 1.0);
		// Uncalibrated the spec limits alone (accuracy.hpp): at 25 °C the 99 %
		// quantile of offset 15, nonlinearity 10, ageing 10, cross 1 mg and 3 % of
		// the 0.14 g on x (uniform), noise 0.4 mg: about 30 mg ≈ 1.7°, more away
		// from 25 °C where the temperature drift adds.
		EXPECT_GT(u.accuracy.value(), std::max(std::fabs(u.pitch.value() - 8.0),
						       std::fabs(u.roll.value() + 4.0)));
		EXPECT_GT(u.accuracy.value(), temp == 25.0 ? 1.6 : 2.2) << temp;
		EXPECT_LT(u.accuracy.value(), temp == 25.0 ? 2.0 : 3.0) << temp;
	}
}

TEST(Pipeline, MotionRestartsTheMean)
{
	bench b;
	b.part.truth = test::awkward_truth(false, false, false);
	b.part.noise_rms = 0.002;
	pipeline_config cfg;
	cfg.average_n = 200;
	cfg.stationarity.settle = 20;
	pipeline p(cfg, b.calibrate_part());
	for (int i = 0; i < 300; ++i)
		p.push(b.read(at_attitude(0, 0), 25));
	EXPECT_EQ(p.current_reading().averaged, 200u);
	// Driving onto a ramp: rotation, then the new attitude.
	for (int i = 0; i < 50; ++i)
		p.push(b.read(at_attitude(0.2 * i, 0), 25, 10.0));
	auto r = p.current_reading();
	EXPECT_FALSE(r.stationary);
	EXPECT_EQ(r.yaw_rate.value(), 10.0);
	EXPECT_EQ(p.motion_events(), 1u);
	std::size_t settled_at = 0;
	for (int i = 0; i < 400; ++i) {
		p.push(b.read(at_attitude(10, 0), 25));
		r = p.current_reading();
		if (r.stationary && !settled_at)
			settled_at = r.averaged;
		if (r.stationary) { // no sample of the flat ground or the motion in the mean
			// 6σ of the mean of `averaged` samples of 2 mg, in degrees.
			const double tol = 0.01 + 6 * 0.002 / std::sqrt(static_cast<double>(r.averaged)) *
							 180 / std::numbers::pi;
			ASSERT_NEAR(r.pitch.value(), 10.0, tol) << i;
		}
	}
	EXPECT_EQ(settled_at, 1u);
	EXPECT_EQ(r.averaged, 200u);
}

TEST(Pipeline, BlockModeAndCalibrationSwap)
{
	bench b;
	b.part.truth = test::awkward_truth(false, false, false);
	pipeline_config cfg;
	cfg.mode = averaging_mode::block;
	cfg.average_n = 50;
	pipeline p(cfg);
	int completed = 0;
	for (int i = 0; i < 149; ++i)
		completed += p.push(b.read(at_attitude(5, 0), 25)) ? 1 : 0;
	EXPECT_EQ(completed, 2);
	EXPECT_EQ(p.current_reading().averaged, 50u);
	const double uncal = p.current_reading().pitch.value();
	EXPECT_GT(std::fabs(uncal - 5.0), 0.3); // 15 mg offset, 3 % gain
	p.set_calibration(b.calibrate_part());
	EXPECT_EQ(p.current_reading().averaged, 0u);
	for (int i = 0; i < 50; ++i)
		p.push(b.read(at_attitude(5, 0), 25));
	EXPECT_NEAR(p.current_reading().pitch.value(), 5.0, 1e-6);
	EXPECT_EQ(p.current_calibration().steps & step_six_position, step_six_position);
}

TEST(Pipeline, MountMatrixAndTwoAxisPart)
{
	bench b;
	b.part.truth = test::awkward_truth(false, false, false);
	b.part.truth.accel_axes = 2;
	pipeline_config cfg;
	cfg.average_n = 10;
	// Sensor turned 90° about z: its y axis points forward.
	cfg.mount = parse_mount_matrix("0, 1, 0; -1, 0, 0; 0, 0, 1");
	const auto cal = b.calibrate_part();
	pipeline p(cfg, cal);
	// Vehicle pitch 6°, roll 3° in sensor frame = mountᵀ · vehicle vector.
	const auto v = at_attitude(6, 3);
	const auto s = to_vehicle(transpose(cfg.mount), v);
	for (int i = 0; i < 10; ++i)
		p.push(b.read(s, 25));
	const auto r = p.current_reading();
	EXPECT_NEAR(r.pitch.value(), 6.0, 1e-6);
	EXPECT_NEAR(r.roll.value(), 3.0, 1e-6);
	// An impossible reading for a 2-axis part (x² + y² > 1): accuracy unknown.
	pipeline q(pipeline_config{}, calibration{});
	sample bad;
	bad.accel_axes = 2;
	bad.accel = {g_force(0.9), g_force(0.8), g_force(0)};
	q.push(bad);
	EXPECT_EQ(q.current_reading().accuracy.value(), 90.0);
}

TEST(Pipeline, NoSampleNoReading)
{
	pipeline p;
	const auto r = p.current_reading();
	EXPECT_EQ(r.averaged, 0u);
	EXPECT_EQ(p.samples(), 0u);
}

namespace {

// 10 000 samples at rest at (-7°, 4°) with 4 mg of noise, one of them replaced
// by `poison` on x at sample 5000; the readings of every complete mean.
struct poisoned_run {
	std::vector<reading> readings;
	std::uint64_t rejected = 0;
	std::uint64_t samples = 0;
	bool stationary_at_end = false;
};

poisoned_run run_with(double poison, averaging_mode mode = averaging_mode::running)
{
	bench b;
	b.part.noise_rms = 0.004;
	pipeline_config cfg;
	cfg.mode = mode;
	pipeline p(cfg);
	poisoned_run out;
	for (int i = 0; i < 10000; ++i) {
		sample s = b.read(at_attitude(-7, 4), 25);
		if (i == 5000)
			s.accel[0] = g_force(poison);
		if (p.push(s))
			out.readings.push_back(p.current_reading());
	}
	out.rejected = p.rejected();
	out.samples = p.samples();
	out.stationary_at_end = p.current_reading().stationary;
	return out;
}

} // namespace

TEST(Pipeline, OneHugeSampleIsRejectedAndPoisonsNothing)
{
	for (double poison : {1e308, 1e200, -1e30, 3.0, std::nan(""), HUGE_VAL}) {
		const poisoned_run r = run_with(poison);
		EXPECT_EQ(r.rejected, 1u) << poison;
		EXPECT_EQ(r.samples, 9999u) << poison;
		EXPECT_TRUE(r.stationary_at_end) << poison;
		ASSERT_EQ(r.readings.size(), 9999u - 99u) << poison;
		for (std::size_t k = 0; k < r.readings.size(); ++k) {
			const reading &x = r.readings[k];
			ASSERT_TRUE(x.valid) << poison << " reading " << k;
			ASSERT_TRUE(x.stationary) << poison << " reading " << k;
			// 4 mg / √100 = 0.4 mg rms of the mean: far inside 0.2°.
			ASSERT_NEAR(x.pitch.value(), -7.0, 0.2) << poison << " reading " << k;
			ASSERT_NEAR(x.roll.value(), 4.0, 0.2) << poison << " reading " << k;
			ASSERT_TRUE(std::isfinite(x.accuracy.value()) && x.accuracy.value() > 0.0)
				<< poison << " reading " << k;
		}
	}
}

TEST(Pipeline, BlockModeRejectsTheHugeSampleToo)
{
	const poisoned_run r = run_with(1e200, averaging_mode::block);
	EXPECT_EQ(r.rejected, 1u);
	ASSERT_EQ(r.readings.size(), 99u); // 9999 samples: 99 complete blocks of 100
	for (const reading &x : r.readings) {
		ASSERT_TRUE(x.valid);
		ASSERT_NEAR(x.pitch.value(), -7.0, 0.2);
	}
}

TEST(Pipeline, ANaNIsNeverAValidReading)
{
	pipeline p;
	EXPECT_FALSE(p.current_reading().valid) << "no sample yet";
	sample s;
	s.accel = {g_force(std::nan("")), g_force(0.0), g_force(1.0)};
	p.push(s);
	EXPECT_FALSE(p.current_reading().valid) << "only a rejected sample";
	EXPECT_EQ(p.current_reading().averaged, 0u);
	// A calibration that yields NaN (a store refuses it; this is the last line).
	calibration bad;
	bad.steps = step_zero;
	bad.axis[0].gain.c = std::nan("");
	p.set_calibration(bad);
	s.accel = {g_force(0.0), g_force(0.0), g_force(1.0)};
	p.push(s);
	const reading r = p.current_reading();
	EXPECT_EQ(r.averaged, 1u);
	EXPECT_FALSE(r.valid);
	p.reset();
	EXPECT_EQ(p.rejected(), 0u);
}

TEST(Pipeline, AveragingBeyondItsBoundIsRefused)
{
	pipeline_config cfg;
	cfg.average_n = max_average_n;
	EXPECT_NO_THROW(pipeline{cfg});
	cfg.average_n = max_average_n + 1;
	EXPECT_THROW(pipeline{cfg}, error);
}

TEST(Pipeline, TrackedOffsetUncertaintyReplacesTheAgeingTermInAccuracy)
{
	// A flip calibration at 25 °C and a noise-free level part: x and y each carry
	// nonlinearity 10 mg and cross-axis 1 mg (uniform) and, untracked, 10 mg of
	// stress and ageing. Tracked with a 3 mg (3σ) uncertainty, σ = 1 mg replaces
	// the 10 mg: the 99 % quantile of U(10) + U(1) + N(1) mg is 11.131 mg
	// (computed independently, by inverting the characteristic function; the
	// pipeline's bound may exceed it by its grid margin and by what its cache
	// adds, 3 % at most): 11.131 mrad = 0.6378°.
	calibration cal;
	cal.steps = step_flip;
	cal.temperature_points = {celsius(25)};
	pipeline_config cfg;
	cfg.average_n = 100;
	pipeline p(cfg, cal);
	auto feed = [&p] {
		for (int i = 0; i < 100; ++i) {
			sample s;
			s.time = std::chrono::milliseconds(i);
			s.accel = {g_force(0.0), g_force(0.0), g_force(1.0)};
			s.temperature = celsius(25);
			p.push(s);
		}
		return p.current_reading().accuracy.value();
	};
	const double untracked = feed();
	band_estimate band;
	band.low = celsius(20);
	band.high = celsius(30);
	for (unsigned i = 0; i < 2; ++i)
		band.axis[i] = {g_force(0.0), milli_g(3.0), true};
	p.set_offset_correction(offset_correction({band}, milli_g(10.0), 0.2));
	const double tracked = feed();
	const double mrad = 1000.0 * std::numbers::pi / 180.0;
	EXPECT_GE(tracked * mrad, 11.130792);
	EXPECT_LE(tracked * mrad, 11.130792 * 1.03);
	// Untracked: U(10) + U(1) + U(10), 18.085 mg: 1.0362°.
	EXPECT_GE(untracked * mrad, 18.085146);
	EXPECT_LE(untracked * mrad, 18.085146 * 1.03);
}
