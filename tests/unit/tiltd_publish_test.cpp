// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "publish_policy.hpp"

using namespace tiltd;

namespace {
reading_values level(double pitch = 1.0, double roll = 2.0)
{
	reading_values v;
	v.pitch = pitch;
	v.roll = roll;
	v.accuracy = 0.5;
	v.temperature = 25.0;
	v.yaw_rate = 0.0;
	v.stationary = true;
	v.averaging = 100;
	v.timestamp = 1000;
	return v;
}
} // namespace

TEST(TiltdPublish, FirstReadingPublishesEverything)
{
	publish_policy p;
	const auto mask = p.update(level());
	EXPECT_EQ(mask, prop_pitch | prop_roll | prop_accuracy | prop_temperature | prop_yaw_rate |
				prop_stationary | prop_averaging | prop_timestamp);
	EXPECT_EQ(p.published().pitch, 1.0);
}

TEST(TiltdPublish, MovesWithinTheDeadbandAreNotRepublished)
{
	publish_policy p({0.01, 0.05, 0.05});
	(void)p.update(level());
	auto v = level(1.009, 2.0 - 0.009);
	v.timestamp = 2000;
	EXPECT_EQ(p.update(v), 0u);
	// Small moves do not accumulate unseen: the reference stays the published value.
	v.pitch = 1.011;
	v.timestamp = 3000;
	EXPECT_EQ(p.update(v), prop_pitch | prop_timestamp);
	EXPECT_EQ(p.published().pitch, 1.011);
	EXPECT_EQ(p.published().roll, 2.0);
}

TEST(TiltdPublish, StateChangesAlwaysGoOut)
{
	publish_policy p;
	(void)p.update(level());
	auto v = level();
	v.stationary = false;
	EXPECT_EQ(p.update(v), prop_stationary); // same timestamp: not republished
	v.averaging = 50;
	v.timestamp = 5;
	EXPECT_EQ(p.update(v), prop_averaging | prop_timestamp);
}

TEST(TiltdPublish, NanIsAChangeBothWays)
{
	publish_policy p;
	(void)p.update(level());
	auto v = level();
	v.pitch = no_reading;
	EXPECT_EQ(p.update(v) & prop_pitch, prop_pitch);
	EXPECT_TRUE(std::isnan(p.published().pitch));
	EXPECT_EQ(p.update(v) & prop_pitch, 0u);
	v.pitch = 1.0;
	EXPECT_EQ(p.update(v) & prop_pitch, prop_pitch);
}

TEST(TiltdPublish, TimestampAloneIsNotNews)
{
	publish_policy p;
	(void)p.update(level());
	auto v = level();
	v.timestamp = 999999;
	EXPECT_EQ(p.update(v), 0u);
}

TEST(TiltdPublish, ResetRepublishes)
{
	publish_policy p;
	(void)p.update(level());
	p.reset();
	EXPECT_NE(p.update(level()) & prop_pitch, 0u);
}

TEST(TiltdPublish, PropertyNamesMatchTheInterface)
{
	const auto n = property_names(prop_pitch | prop_timestamp | prop_pending);
	ASSERT_EQ(n.size(), 3u);
	EXPECT_EQ(std::string(n[0]), "Pitch");
	EXPECT_EQ(std::string(n[1]), "Timestamp");
	EXPECT_EQ(std::string(n[2]), "Pending");
	EXPECT_EQ(property_names(main_interface_props).size(), 12u);
	EXPECT_EQ(property_names(calibration_interface_props).size(), 3u);
}
