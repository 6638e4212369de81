// SPDX-License-Identifier: MIT
// The JSON of a reading: every field from known property values, units,
// rounding, the time, and null where tiltd has no value.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "payload.hpp"

using namespace tilt_mqtt;
using tiltd::property;

namespace {

tiltd::property_values running_reading()
{
	tiltd::property_values v;
	v[property::pitch] = 5.012345678;
	v[property::roll] = -2.98765;
	v[property::accuracy] = 0.41234;
	v[property::temperature] = 25.1289;
	v[property::yaw_rate] = -0.00049;
	v[property::stationary] = true;
	v[property::averaging] = std::uint32_t{100};
	// 2023-11-14T22:13:20Z is 1 700 000 000 s after the epoch.
	v[property::timestamp] = std::uint64_t{1700000000123456};
	v[property::sensor_state] = std::string("running");
	v[property::calibration_state] = std::string("zero+flip");
	v[property::sensor] = std::string("adxc1501 SIM0001 dummy");
	return v;
}

} // namespace

TEST(MqttPayload, EveryFieldOfAReading)
{
	const auto j = nlohmann::json::parse(reading_payload(running_reading(), true));
	EXPECT_DOUBLE_EQ(j.at("pitch").get<double>(), 5.0123);
	EXPECT_DOUBLE_EQ(j.at("roll").get<double>(), -2.9877);
	EXPECT_DOUBLE_EQ(j.at("accuracy").get<double>(), 0.4123);
	EXPECT_DOUBLE_EQ(j.at("temperature").get<double>(), 25.13);
	EXPECT_DOUBLE_EQ(j.at("yaw_rate").get<double>(), 0.0); // -0.00049 rounds to 0, not -0
	EXPECT_FALSE(std::signbit(j.at("yaw_rate").get<double>()));
	EXPECT_EQ(j.at("stationary"), true);
	EXPECT_EQ(j.at("averaging"), 100);
	EXPECT_EQ(j.at("time"), "2023-11-14T22:13:20.123456Z");
	EXPECT_EQ(j.at("timestamp_us").get<std::uint64_t>(), 1700000000123456u);
	EXPECT_EQ(j.at("sensor_state"), "running");
	EXPECT_EQ(j.at("calibration"), "zero+flip");
	EXPECT_EQ(j.at("sensor"), "adxc1501 SIM0001 dummy");
	EXPECT_EQ(j.at("units"), nlohmann::json::parse(R"({"pitch": "deg", "roll": "deg",
		"accuracy": "deg", "temperature": "Cel", "yaw_rate": "deg/s"})"));
	EXPECT_DOUBLE_EQ(j.at("accuracy_confidence").get<double>(), 0.99);
	EXPECT_EQ(j.size(), 14u);
}

TEST(MqttPayload, RoundedValuesPrintAsTheirDecimals)
{
	const std::string text = reading_payload(running_reading(), true);
	EXPECT_NE(text.find("\"pitch\":5.0123,"), std::string::npos) << text;
	EXPECT_NE(text.find("\"temperature\":25.13,"), std::string::npos) << text;
	EXPECT_EQ(text.find('\n'), std::string::npos) << "one line";
}

TEST(MqttPayload, NoReadingIsNull)
{
	tiltd::property_values v; // every reading NaN, timestamp 0
	v[property::sensor_state] = std::string("no-sensor");
	const auto j = nlohmann::json::parse(reading_payload(v, true));
	for (const char *k : {"pitch", "roll", "accuracy", "temperature", "yaw_rate", "stationary", "time",
			      "timestamp_us"})
		EXPECT_TRUE(j.at(k).is_null()) << k;
	EXPECT_EQ(j.at("sensor_state"), "no-sensor");
	EXPECT_EQ(j.at("averaging"), 0);
}

TEST(MqttPayload, TiltdOffTheBusIsUnavailable)
{
	const auto j = nlohmann::json::parse(reading_payload(running_reading(), false));
	EXPECT_EQ(j.at("sensor_state"), "unavailable");
	EXPECT_TRUE(j.at("pitch").is_null());
	EXPECT_TRUE(j.at("time").is_null());
	EXPECT_TRUE(j.at("calibration").is_null());
	EXPECT_TRUE(j.at("sensor").is_null());
}

TEST(MqttPayload, Rfc3339)
{
	EXPECT_EQ(rfc3339_utc(0), "1970-01-01T00:00:00.000000Z");
	// 2000-02-29 (a leap day) 12:34:56.000789 UTC = 951827696 s.
	EXPECT_EQ(rfc3339_utc(951827696000789), "2000-02-29T12:34:56.000789Z");
}

TEST(MqttPayload, ForeignBytesInAStringDoNotThrow)
{
	auto v = running_reading();
	v[property::sensor] = std::string("bad \xff byte");
	const auto j = nlohmann::json::parse(reading_payload(v, true));
	EXPECT_EQ(j.at("sensor").get<std::string>().substr(0, 4), "bad ");
}
