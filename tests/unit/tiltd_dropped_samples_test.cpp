// SPDX-License-Identifier: MIT
// SamplesDropped from the samples' timestamps: known streams with known gaps
// give their counts; jitter within a period, the outage before a new stream, a
// stall and sources without a rate or without timestamps count nothing; a count
// that moves is announced with the reading.
#include <gtest/gtest.h>

#include <chrono>

#include "dropped_samples.hpp"
#include "manager.hpp"
#include "publish_policy.hpp"
#include "tilt/dummy_backend.hpp"

using namespace tiltd;
using namespace std::chrono;

namespace {

constexpr nanoseconds period = milliseconds(1); // 1 kHz

// n samples from `first` on the 1 kHz grid.
void stream(dropped_samples &d, std::int64_t first, std::int64_t n)
{
	for (std::int64_t i = first; i < first + n; ++i)
		d.push(i * period);
}

} // namespace

TEST(TiltdDroppedSamples, AContiguousStreamDropsNothing)
{
	dropped_samples d;
	d.restart(1000.0);
	stream(d, 0, 10000);
	EXPECT_EQ(d.count(), 0u);
}

TEST(TiltdDroppedSamples, EachGapCountsTheSamplesItSkipped)
{
	dropped_samples d;
	d.restart(1000.0);
	stream(d, 0, 100);   // 0..99
	stream(d, 105, 100); // 100..104 missing: 5
	EXPECT_EQ(d.count(), 5u);
	stream(d, 206, 10); // 205 missing: 1
	EXPECT_EQ(d.count(), 6u);
	stream(d, 1216, 1); // a full 1000-sample buffer lost
	EXPECT_EQ(d.count(), 1006u);
}

TEST(TiltdDroppedSamples, JitterWithinAPeriodIsNotADrop)
{
	// Stamps anywhere in [own DRDY, own DRDY + 0.45 period): consecutive gaps
	// from 0.55 to 1.45 periods.
	dropped_samples d;
	d.restart(1000.0);
	for (std::int64_t i = 0; i < 2000; ++i)
		d.push(i * period + (i % 2 ? microseconds(450) : microseconds(0)));
	EXPECT_EQ(d.count(), 0u);
	// A drop between jittered stamps still counts: 1999 (late), 2001 (early).
	d.push(2001 * period);
	EXPECT_EQ(d.count(), 1u);
}

TEST(TiltdDroppedSamples, ANewStreamCountsAfreshAndItsOutageIsNoDrop)
{
	dropped_samples d;
	d.restart(1000.0);
	stream(d, 0, 10);
	stream(d, 12, 10); // 10 and 11 missing
	ASSERT_EQ(d.count(), 2u);
	d.restart(1000.0); // the device came back after 2 s
	EXPECT_EQ(d.count(), 0u);
	stream(d, 2023, 100);
	EXPECT_EQ(d.count(), 0u);
	stream(d, 2126, 1); // 2123..2125 missing
	EXPECT_EQ(d.count(), 3u);
}

TEST(TiltdDroppedSamples, AStallIsNoDropAndKeepsTheCount)
{
	dropped_samples d;
	d.restart(1000.0);
	stream(d, 0, 10);
	stream(d, 11, 10); // 10 missing
	d.stalled();       // DRDY stopped for 3 s, tiltd asking all along
	stream(d, 3022, 10);
	EXPECT_EQ(d.count(), 1u);
	stream(d, 3034, 1); // 2 missing after the stall
	EXPECT_EQ(d.count(), 3u);
}

TEST(TiltdDroppedSamples, WithoutARateOrTimestampsNothingIsCounted)
{
	dropped_samples no_rate;
	no_rate.restart(0.0);
	no_rate.push(milliseconds(0));
	no_rate.push(seconds(5));
	EXPECT_EQ(no_rate.count(), 0u);

	dropped_samples no_time; // an IIO device without a timestamp channel
	no_time.restart(1000.0);
	for (int i = 0; i < 100; ++i)
		no_time.push(nanoseconds(0));
	EXPECT_EQ(no_time.count(), 0u);
}

TEST(TiltdDroppedSamples, TheSimulatedPartDropsNothingAtItsRate)
{
	// The dummy backend tiltd's tests run on, 5 s of it read in uneven batches
	// (unpaced: simulated time, as fast as the test reads).
	tilt::dummy_config cfg = parse_dummy_scenario("pitch=5,vibration=0.3@30", 1, 1000.0);
	cfg.paced = false;
	tilt::dummy_backend b(cfg);
	dropped_samples d;
	d.restart(b.info().sample_rate_hz);
	std::size_t seen = 0;
	for (std::size_t batch = 1; seen < 5000; batch = batch * 3 % 997 + 1)
		(void)b.read(
			[&](const tilt::sample &s) {
				d.push(s.time);
				++seen;
			},
			batch);
	EXPECT_EQ(d.count(), 0u);
}

TEST(TiltdDroppedSamples, ACountIsCarriedByAReadingThatMovesNeverAlone)
{
	// SamplesDropped rides on the publish policy like Timestamp (rule
	// with_reading): a count that moves while the reading stands still wakes
	// nobody; the next reading announced carries it.
	publish_policy p({0.01, 0.05, 0.05});
	property_values v;
	v[property::pitch] = 1.0;
	v[property::timestamp] = std::uint64_t{1000};
	(void)p.update(v);
	v[property::timestamp] = std::uint64_t{2000};
	v[property::samples_dropped] = std::uint64_t{3};
	EXPECT_EQ(p.update(v), 0u);
	v[property::pitch] = 1.5;
	v[property::timestamp] = std::uint64_t{3000};
	EXPECT_EQ(p.update(v), tilt1::bit(property::pitch) | tilt1::bit(property::samples_dropped) |
				       tilt1::bit(property::timestamp));
	EXPECT_EQ(std::get<std::uint64_t>(p.published()[property::samples_dropped]), 3u);
}
