// SPDX-License-Identifier: MIT
// The in-service offset tracker against synthetic histories with known offsets:
// each period is gravity at a drawn orientation plus the injected offset plus a
// little noise, so the expected correction is the injected offset itself.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tilt/error.hpp"
#include "tilt/offset_tracker.hpp"
#include "tilt/offset_tracking.hpp"
#include "tilt/part_model.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/stationary_periods.hpp"

using namespace tilt;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// Gravity in the sensor frame at pitch p, roll r (degrees), the tri-axis convention
// pitch = atan2(x, √(y² + z²)).
std::array<double, 3> gravity(double pitch, double roll)
{
	const double p = pitch * deg, r = roll * deg;
	return {std::sin(p), -std::cos(p) * std::sin(r), std::cos(p) * std::cos(r)};
}

stationary_period period(double pitch, double roll, double t, const std::array<double, 3> &offset_mg,
			 noise_generator &rng, double noise_mg = 0.05)
{
	const auto g = gravity(pitch, roll);
	stationary_period p;
	for (std::size_t i = 0; i < 3; ++i)
		p.accel[i] = g_force(g[i] + offset_mg[i] / 1000.0 + noise_mg / 1000.0 * rng.gaussian());
	p.temperature = celsius(t);
	p.samples = 5000;
	return p;
}

// Parkings at everyday slopes: pitch and roll each within ±max_deg.
void feed(offset_tracker &t, std::size_t n, double max_pitch, double max_roll, double temp,
	  const std::array<double, 3> &offset_mg, std::uint64_t seed = 1)
{
	noise_generator rng(seed);
	for (std::size_t k = 0; k < n; ++k) {
		const double pitch = rng.uniform(-max_pitch, max_pitch);
		const double roll = rng.uniform(-max_roll, max_roll);
		EXPECT_EQ(t.add(period(pitch, roll, temp, offset_mg, rng)), period_verdict::kept);
	}
}

double mg(g_force g)
{
	return g.value() * 1000.0;
}

} // namespace

TEST(OffsetTracker, RecoversInjectedOffsetsFromEverydaySlopes)
{
	offset_tracker t;
	const std::array<double, 3> injected{6.0, -4.0, 8.0};
	feed(t, 60, 10.0, 10.0, 22.0, injected);
	const auto at = t.at(celsius(25.0));
	for (std::size_t i = 0; i < 3; ++i) {
		EXPECT_TRUE(at[i].tracked) << "axis " << i;
		EXPECT_NEAR(mg(at[i].offset), injected[i], 0.3) << "axis " << i;
		EXPECT_LT(at[i].uncertainty.value(), 2.0) << "axis " << i;
	}
	EXPECT_EQ(t.periods_seen(), 60u);
	EXPECT_EQ(t.periods_used(), 60u);
}

TEST(OffsetTracker, AnAxisWithoutOrientationDiversityGetsNoCorrection)
{
	// Pitch varies (x observable), roll stays within ±0.5° (y is not).
	offset_tracker t;
	feed(t, 60, 10.0, 0.5, 22.0, {6.0, -4.0, 8.0});
	const auto at = t.at(celsius(25.0));
	EXPECT_TRUE(at[0].tracked);
	EXPECT_NEAR(mg(at[0].offset), 6.0, 0.3);
	EXPECT_FALSE(at[1].tracked);
	EXPECT_EQ(at[1].offset.value(), 0.0);
	EXPECT_EQ(at[1].uncertainty.value(), 10.0); // the limit: nothing learnt
	// z is seen along gravity in every period: observable from |a| alone. With y
	// held at 0 its -4 mg moves |a| by 4 mg·sin(roll) ≤ 0.04 mg.
	EXPECT_TRUE(at[2].tracked);
	EXPECT_NEAR(mg(at[2].offset), 8.0, 0.3);
}

TEST(OffsetTracker, LevelParkingsOnlyTrackZAlone)
{
	offset_tracker t;
	feed(t, 60, 0.5, 0.5, 22.0, {6.0, -4.0, 8.0});
	const auto at = t.at(celsius(25.0));
	EXPECT_FALSE(at[0].tracked);
	EXPECT_FALSE(at[1].tracked);
	EXPECT_EQ(at[0].offset.value(), 0.0);
	EXPECT_EQ(at[1].offset.value(), 0.0);
	EXPECT_TRUE(at[2].tracked);
	EXPECT_NEAR(mg(at[2].offset), 8.0, 0.3);
}

TEST(OffsetTracker, TooFewPeriodsCorrectNothing)
{
	offset_tracker t;
	feed(t, 7, 10.0, 10.0, 22.0, {6.0, -4.0, 8.0}); // min_periods is 8
	for (const auto &a : t.at(celsius(25.0))) {
		EXPECT_FALSE(a.tracked);
		EXPECT_EQ(a.offset.value(), 0.0);
	}
}

TEST(OffsetTracker, OutliersAreGatedOrWeightedOut)
{
	offset_tracker t;
	const std::array<double, 3> injected{6.0, -4.0, 8.0};
	noise_generator rng(7);
	std::size_t gated = 0;
	for (std::size_t k = 0; k < 60; ++k) {
		auto p = period(rng.uniform(-10, 10), rng.uniform(-10, 10), 22.0, injected, rng);
		if (k % 10 == 3) {
			// A bump during the period: |a| 30 mg high, within the gate.
			for (auto &a : p.accel)
				a *= 1.03;
		} else if (k % 20 == 7) {
			// Towed or pushed: 120 mg beyond 1 g, beyond the gate.
			for (auto &a : p.accel)
				a *= 1.12;
			++gated;
		}
		const auto v = t.add(p);
		EXPECT_EQ(v == period_verdict::gated, k % 20 == 7 && k % 10 != 3) << k;
	}
	EXPECT_EQ(t.periods_rejected(), gated);
	const auto at = t.at(celsius(25.0));
	for (std::size_t i = 0; i < 3; ++i)
		EXPECT_NEAR(mg(at[i].offset), injected[i], 0.3) << "axis " << i;
	// The six bumped periods carry no weight.
	EXPECT_EQ(t.periods_used(), t.periods_kept() - 6);
}

TEST(OffsetTracker, NeverCorrectsBeyondTheLimit)
{
	offset_tracker_config cfg;
	cfg.limit = milli_g(5.0);
	offset_tracker t(cfg);
	feed(t, 60, 10.0, 10.0, 22.0, {25.0, -25.0, 20.0});
	const auto at = t.at(celsius(25.0));
	EXPECT_EQ(mg(at[0].offset), 5.0);
	EXPECT_EQ(mg(at[1].offset), -5.0);
	EXPECT_EQ(mg(at[2].offset), 5.0);
	for (const auto &a : at)
		EXPECT_LE(a.uncertainty.value(), 5.0);
}

TEST(OffsetTracker, IsDeterministicAndRestoresExactly)
{
	offset_tracker a, b;
	feed(a, 80, 10.0, 10.0, 22.0, {3.0, 2.0, -7.0}, 11);
	feed(b, 80, 10.0, 10.0, 22.0, {3.0, 2.0, -7.0}, 11);
	offset_tracker c;
	std::vector<stationary_period> flat;
	for (const auto &band : a.periods())
		flat.insert(flat.end(), band.begin(), band.end());
	c.restore(flat, a.periods_seen(), a.periods_rejected());
	for (double temp : {-40.0, 0.0, 22.0, 25.0, 60.0, 105.0}) {
		EXPECT_EQ(a.at(celsius(temp)), b.at(celsius(temp))) << temp;
		EXPECT_EQ(a.at(celsius(temp)), c.at(celsius(temp))) << temp;
	}
	EXPECT_EQ(c.periods_used(), a.periods_used());
	EXPECT_EQ(c.periods_seen(), 80u);
}

TEST(OffsetTracker, BandsAreInterpolatedAndHeldBeyondTheData)
{
	offset_tracker t; // bands of 10 °C from -40: 22 °C in [20, 30), 42 °C in [40, 50)
	feed(t, 60, 10.0, 10.0, 22.0, {5.0, 0.0, 0.0}, 3);
	feed(t, 60, 10.0, 10.0, 42.0, {-5.0, 0.0, 0.0}, 4);
	EXPECT_NEAR(mg(t.at(celsius(25.0))[0].offset), 5.0, 0.3);
	EXPECT_NEAR(mg(t.at(celsius(45.0))[0].offset), -5.0, 0.3);
	EXPECT_NEAR(mg(t.at(celsius(35.0))[0].offset), 0.0, 0.3); // halfway between the centres
	const auto far = t.at(celsius(85.0))[0];                  // 40 °C beyond the last centre
	EXPECT_TRUE(far.tracked);
	EXPECT_NEAR(mg(far.offset), -5.0, 0.3);
	const double near_u = t.at(celsius(45.0))[0].uncertainty.value();
	EXPECT_NEAR(far.uncertainty.value(), std::min(10.0, near_u + 0.2 * 40.0), 1e-9);
	// Between the centres the uncertainty is interpolated and grows, at 0.2 mg
	// per °C, with the distance to the nearer centre: 5 °C at 30 °C, 10 at 35 °C.
	const double u25 = t.at(celsius(25.0))[0].uncertainty.value();
	EXPECT_NEAR(t.at(celsius(30.0))[0].uncertainty.value(), 0.75 * u25 + 0.25 * near_u + 1.0, 1e-9);
	EXPECT_NEAR(t.at(celsius(35.0))[0].uncertainty.value(), 0.5 * u25 + 0.5 * near_u + 2.0, 1e-9);
}

TEST(OffsetTracker, OldPeriodsLeaveABandThatIsFull)
{
	offset_tracker_config cfg;
	cfg.max_periods_per_band = 40;
	offset_tracker t(cfg);
	feed(t, 40, 10.0, 10.0, 22.0, {2.0, 2.0, 2.0}, 5);
	feed(t, 40, 10.0, 10.0, 22.0, {7.0, -3.0, 6.0}, 6); // the offset aged
	EXPECT_EQ(t.periods_kept(), 40u);
	const auto at = t.at(celsius(25.0));
	EXPECT_NEAR(mg(at[0].offset), 7.0, 0.3);
	EXPECT_NEAR(mg(at[1].offset), -3.0, 0.3);
	EXPECT_NEAR(mg(at[2].offset), 6.0, 0.3);
}

TEST(OffsetTracker, ATwoAxisPartIsNeverCorrected)
{
	offset_tracker t({}, 2);
	noise_generator rng(1);
	for (int k = 0; k < 50; ++k)
		EXPECT_EQ(t.add(period(rng.uniform(-10, 10), rng.uniform(-10, 10), 22.0, {6, -4, 0}, rng)),
			  period_verdict::two_axis);
	for (const auto &a : t.at(celsius(25.0))) {
		EXPECT_FALSE(a.tracked);
		EXPECT_EQ(a.offset.value(), 0.0);
		EXPECT_EQ(a.uncertainty.value(), 10.0);
	}
	EXPECT_EQ(t.periods_kept(), 0u);
	EXPECT_EQ(t.periods_rejected(), 50u);
}

TEST(OffsetTracker, ShortAndNonFinitePeriodsAreRefused)
{
	offset_tracker t;
	noise_generator rng(1);
	auto p = period(1, 1, 22, {0, 0, 0}, rng);
	p.samples = 999;
	EXPECT_EQ(t.add(p), period_verdict::too_short);
	p.samples = 5000;
	p.accel[0] = g_force(std::nan(""));
	EXPECT_EQ(t.add(p), period_verdict::not_finite);
	EXPECT_EQ(t.periods_kept(), 0u);
	EXPECT_THROW(offset_tracker({}, 1), tilt::error);
	offset_tracker_config no_width;
	no_width.band_width = celsius(0.0);
	EXPECT_THROW(offset_tracker{no_width}, tilt::error);
}

// The collector: a stretch at rest loses its first chunk (settling) and its last
// complete one (the guard before motion) and the partial chunk.
TEST(StationaryPeriods, AStretchAtRestIsOnePeriodWithoutItsEdges)
{
	stationary_period_collector c; // chunks of 500, at least 4
	sample s;
	s.temperature = celsius(30.0);
	int done = 0;
	for (int k = 0; k < 5200; ++k) {
		// The first and last chunks hold values that must not reach the mean.
		const bool edge = k < 500 || k >= 4500;
		s.accel = {g_force(edge ? 0.5 : 0.1), g_force(0.2), g_force(edge ? 0.5 : 0.97)};
		done += c.push(s, true) ? 1 : 0;
	}
	EXPECT_EQ(done, 0);
	ASSERT_TRUE(c.push(s, false));
	// Chunks 1…10 complete (5000 samples); 1 settles, 10 guards, 200 partial.
	EXPECT_EQ(c.last().samples, 4000u);
	EXPECT_NEAR(c.last().accel[0], 0.1, 1e-12);
	EXPECT_NEAR(c.last().accel[2], 0.97, 1e-12);
	EXPECT_NEAR(c.last().temperature, 30.0, 1e-12);
	EXPECT_FALSE(c.push(s, false));
}

TEST(StationaryPeriods, ShortStretchesAndFlush)
{
	stationary_period_collector c;
	sample s;
	for (int k = 0; k < 2999; ++k) // 5 complete chunks: 1 settles, 1 guards, 3 < 4
		EXPECT_FALSE(c.push(s, true));
	EXPECT_FALSE(c.flush());
	for (int k = 0; k < 3000; ++k) // 6 chunks: 4 kept
		EXPECT_FALSE(c.push(s, true));
	EXPECT_TRUE(c.flush());
	EXPECT_EQ(c.last().samples, 2000u);
}

TEST(StationaryPeriods, ATemperatureDriftSplitsAPeriod)
{
	stationary_period_collector c; // split after 2 °C
	sample s;
	s.accel = {g_force(0.0), g_force(0.0), g_force(1.0)};
	std::vector<raw_period> got;
	for (int k = 0; k < 40000; ++k) {
		s.temperature = celsius(80.0 - k * 0.001); // cooling, 1 °C per 1000 samples
		if (c.push(s, true))
			got.push_back(c.last());
	}
	ASSERT_GE(got.size(), 10u);
	for (const auto &p : got)
		EXPECT_LE(p.samples, 3000u);
	EXPECT_GT(got.front().temperature, got.back().temperature + 20.0);
}

TEST(OffsetTracking, ThePipelineSubtractsTheCorrection)
{
	offset_tracker t;
	feed(t, 60, 10.0, 10.0, 22.0, {6.0, -4.0, 8.0});
	pipeline p;
	sample s;
	s.accel = {g_force(0.1), g_force(0.2), g_force(0.97)};
	s.temperature = celsius(25.0);
	for (int k = 0; k < 100; ++k)
		p.push(s);
	const auto before = p.mean_accel();
	p.set_offset_correction(t.correction());
	const auto after = p.mean_accel();
	const auto at = t.at(celsius(25.0));
	for (std::size_t i = 0; i < 3; ++i)
		EXPECT_NEAR(before[i].value() - after[i].value(), at[i].offset.value(), 1e-12);
}

// A history through the whole chain (part → pipeline → periods → tracker): a
// simulated ideal part with a known offset added after calibration, parked at
// slopes with motion between the parkings.
TEST(OffsetTracking, LearnsAnOffsetFromParkingsThroughThePipeline)
{
	const std::array<double, 3> injected{-7.0, 5.0, 9.0};
	offset_tracking tr{offset_tracker{}};
	pipeline p;
	noise_generator rng(42);
	std::int64_t time_ns = 0;
	auto push = [&](const std::array<double, 3> &a, double noise) {
		sample s;
		time_ns += 1000000;
		s.time = std::chrono::nanoseconds(time_ns);
		for (std::size_t i = 0; i < 3; ++i)
			s.accel[i] = g_force(a[i] + injected[i] / 1000.0 + noise * rng.gaussian());
		s.temperature = celsius(22.0);
		p.push(s);
		tr.observe(s, p);
	};
	for (int parking = 0; parking < 30; ++parking) {
		const auto g = gravity(rng.uniform(-10, 10), rng.uniform(-10, 10));
		for (int k = 0; k < 500; ++k) // driving: 0.3 g of vibration
			push(g, 0.3);
		for (int k = 0; k < 4000; ++k) // parked: 4 mg of noise
			push(g, 0.004);
	}
	tr.finish(p);
	EXPECT_EQ(tr.tracker().periods_kept(), 30u);
	const auto at = tr.tracker().at(celsius(22.0));
	for (std::size_t i = 0; i < 3; ++i) {
		EXPECT_TRUE(at[i].tracked);
		EXPECT_NEAR(mg(at[i].offset), injected[i], 0.5) << "axis " << i;
	}
	// Applied: the pipeline's mean now reads gravity without the offset.
	const auto g = gravity(3.0, -2.0);
	for (int k = 0; k < 100; ++k)
		push(g, 0.0);
	const auto m = p.mean_accel();
	for (std::size_t i = 0; i < 3; ++i)
		EXPECT_NEAR(m[i].value(), g[i], 0.0005) << "axis " << i;
}
