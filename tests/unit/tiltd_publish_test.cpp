// SPDX-License-Identifier: MIT
// The publish policy and the property table it is driven by.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "publish_policy.hpp"

using namespace tiltd;
using tilt1::bit;

namespace {

property_values level(double pitch = 1.0, double roll = 2.0)
{
	property_values v;
	v[property::pitch] = pitch;
	v[property::roll] = roll;
	v[property::accuracy] = 0.5;
	v[property::temperature] = 25.0;
	v[property::yaw_rate] = 0.0;
	v[property::stationary] = true;
	v[property::averaging] = std::uint32_t{100};
	v[property::timestamp] = std::uint64_t{1000};
	return v;
}

double num(const property_value &v) { return std::get<double>(v); }

} // namespace

TEST(TiltdPublish, FirstReadingPublishesEverythingOfTheReading)
{
	publish_policy p;
	auto v = level();
	v[property::sensor_state] = std::string("running"); // state: never the policy's
	const auto mask = p.update(v);
	EXPECT_EQ(mask, bit(property::pitch) | bit(property::roll) | bit(property::accuracy) |
				bit(property::temperature) | bit(property::yaw_rate) | bit(property::stationary) |
				bit(property::averaging) | bit(property::timestamp));
	// level() holds no SamplesDropped: nothing to carry with the reading.
	EXPECT_EQ(mask, reading_properties() & ~bit(property::samples_dropped));
	EXPECT_EQ(num(p.published()[property::pitch]), 1.0);
}

TEST(TiltdPublish, MovesWithinTheDeadbandAreNotRepublished)
{
	publish_policy p({0.01, 0.05, 0.05});
	(void)p.update(level());
	auto v = level(1.009, 2.0 - 0.009);
	v[property::timestamp] = std::uint64_t{2000};
	EXPECT_EQ(p.update(v), 0u);
	// Small moves do not accumulate unseen: the reference stays the published value.
	v[property::pitch] = 1.011;
	v[property::timestamp] = std::uint64_t{3000};
	EXPECT_EQ(p.update(v), bit(property::pitch) | bit(property::timestamp));
	EXPECT_EQ(num(p.published()[property::pitch]), 1.011);
	EXPECT_EQ(num(p.published()[property::roll]), 2.0);
}

TEST(TiltdPublish, EachReadingHasItsOwnDeadband)
{
	publish_policy p({0.01, 0.05, 0.2});
	(void)p.update(level());
	auto v = level();
	v[property::temperature] = 25.04; // within 0.05 °C
	v[property::yaw_rate] = 0.15;     // within 0.2 °/s
	EXPECT_EQ(p.update(v), 0u);
	v[property::temperature] = 25.06;
	v[property::yaw_rate] = 0.25;
	EXPECT_EQ(p.update(v), bit(property::temperature) | bit(property::yaw_rate));
}

TEST(TiltdPublish, StateChangesAlwaysGoOut)
{
	publish_policy p;
	(void)p.update(level());
	auto v = level();
	v[property::stationary] = false;
	EXPECT_EQ(p.update(v), bit(property::stationary)); // same timestamp: not republished
	v[property::averaging] = std::uint32_t{50};
	v[property::timestamp] = std::uint64_t{5};
	EXPECT_EQ(p.update(v), bit(property::averaging) | bit(property::timestamp));
}

TEST(TiltdPublish, NanIsAChangeBothWays)
{
	publish_policy p;
	(void)p.update(level());
	auto v = level();
	v[property::pitch] = no_reading;
	EXPECT_EQ(p.update(v) & bit(property::pitch), bit(property::pitch));
	EXPECT_TRUE(std::isnan(num(p.published()[property::pitch])));
	EXPECT_EQ(p.update(v) & bit(property::pitch), 0u);
	v[property::pitch] = 1.0;
	EXPECT_EQ(p.update(v) & bit(property::pitch), bit(property::pitch));
}

TEST(TiltdPublish, TimestampAloneIsNotNews)
{
	publish_policy p;
	(void)p.update(level());
	auto v = level();
	v[property::timestamp] = std::uint64_t{999999};
	EXPECT_EQ(p.update(v), 0u);
}

TEST(TiltdPublish, ResetRepublishes)
{
	publish_policy p;
	(void)p.update(level());
	p.reset();
	EXPECT_NE(p.update(level()) & bit(property::pitch), 0u);
}

TEST(TiltdProperties, EmptyValuesHaveTheTablesSignature)
{
	const property_values v;
	for (const auto &p : tilt1::properties)
		EXPECT_STREQ(signature_of(v[p.id]), p.signature) << p.name;
	EXPECT_TRUE(std::isnan(num(v[property::pitch])));
}

// The table is the API: every property of daemon/org.tiltd.Tilt1.xml, on its
// interface with its type, in the XML's order, and nothing else.
TEST(TiltdProperties, TableMatchesTheInterfaceXml)
{
	std::ifstream in(std::string(TILT_SOURCE_DIR) + "/daemon/org.tiltd.Tilt1.xml");
	ASSERT_TRUE(in) << "daemon/org.tiltd.Tilt1.xml";
	std::stringstream text;
	text << in.rdbuf();
	const std::string xml = text.str();
	const std::regex item(R"re(<interface name="([^"]+)"|<property name="([^"]+)" type="([^"]+)")re");
	std::string interface;
	std::size_t i = 0;
	for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator(); ++it) {
		const auto &m = *it;
		if (m[1].matched) {
			interface = m[1];
			continue;
		}
		ASSERT_LT(i, tilt1::properties.size()) << "the XML has more properties: " << m[2];
		const auto &p = tilt1::properties[i++];
		EXPECT_EQ(m[2], p.name);
		EXPECT_EQ(m[3], p.signature) << p.name;
		EXPECT_EQ(interface, p.interface) << p.name;
	}
	EXPECT_EQ(i, tilt1::properties.size());
	EXPECT_EQ(tilt1::interface_properties(tilt1::main_interface) |
			  tilt1::interface_properties(tilt1::calibration_interface),
		  (1u << tilt1::property_count) - 1);
	EXPECT_EQ(tilt1::find_property(tilt1::calibration_interface, "Pitch"), nullptr);
	ASSERT_NE(tilt1::find_property(tilt1::main_interface, "Pitch"), nullptr);
}
