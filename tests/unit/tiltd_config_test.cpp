// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "config.hpp"

using namespace tiltd;

TEST(TiltdConfig, EmptyTextGivesTheDefaults)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("", {}, w);
	EXPECT_TRUE(w.empty());
	EXPECT_EQ(s, settings{});
	EXPECT_EQ(s.backend, backend_kind::iio);
	EXPECT_EQ(s.publish_rate, 10.0);
	EXPECT_EQ(s.deadband, 0.01);
	EXPECT_EQ(s.state_dir, "/var/lib/tiltd");
}

TEST(TiltdConfig, FileValuesAreRead)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[sensor]\nbackend = dummy\nsample_rate = 500\n"
					    "dummy_scenario = pitch=3,roll=-2\n"
					    "[output]\npublish_rate=5\ndeadband=0.05\naveraging=250\n"
					    "[alarm]\nchip=gpiochip1\nline=SLOPE\nangle=8\nhysteresis=1\n"
					    "active_low=yes\n",
					    {}, w);
	EXPECT_TRUE(w.empty()) << w.front();
	EXPECT_EQ(s.backend, backend_kind::dummy);
	EXPECT_EQ(s.sample_rate, 500.0);
	EXPECT_EQ(s.dummy_scenario, "pitch=3,roll=-2");
	EXPECT_EQ(s.publish_rate, 5.0);
	EXPECT_EQ(s.deadband, 0.05);
	EXPECT_EQ(s.averaging, 250u);
	EXPECT_TRUE(s.alarm.enabled());
	EXPECT_EQ(s.alarm.line, "SLOPE");
	EXPECT_EQ(s.alarm.angle, 8.0);
	EXPECT_TRUE(s.alarm.active_low);
}

TEST(TiltdConfig, BadFileValuesWarnAndFallBack)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[sensor]\nbackend = magic\n[output]\npublish_rate = fast\n"
					    "deadband = -1\naveraging = 0\n[alarm]\nactive_low = maybe\n",
					    {}, w);
	EXPECT_EQ(w.size(), 5u);
	EXPECT_EQ(s, settings{});
	bool named = false;
	for (const auto &m : w)
		named = named || (m.find("publish_rate=fast") != std::string::npos &&
				  m.find("using the default") != std::string::npos);
	EXPECT_TRUE(named);
}

TEST(TiltdConfig, SyntaxErrorIsAWarning)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[output]\ndeadband = 0.2\nthis is not ini\n", {}, w);
	ASSERT_FALSE(w.empty());
	EXPECT_NE(w.front().find("line 3"), std::string::npos) << w.front();
	EXPECT_EQ(s.deadband, 0.2);
}

TEST(TiltdConfig, CommandLineWinsOverTheFile)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[output]\ndeadband = 0.2\n",
					    {{"output.deadband", "0.5"}, {"sensor.backend", "replay"}}, w);
	EXPECT_EQ(s.deadband, 0.5);
	EXPECT_EQ(s.backend, backend_kind::replay);
}

TEST(TiltdConfig, BadCommandLineValueIsAnError)
{
	std::vector<std::string> w;
	EXPECT_THROW((void)resolve_settings("", {{"output.publish_rate", "0"}}, w), config_error);
	EXPECT_THROW((void)resolve_settings("", {{"output.averaging", "-3"}}, w), config_error);
	EXPECT_THROW((void)resolve_settings("", {{"sensor.backend", "usb"}}, w), config_error);
	EXPECT_THROW((void)resolve_settings("", {{"no.such", "1"}}, w), config_error);
	try {
		(void)resolve_settings("", {{"output.deadband", "wide"}}, w);
		FAIL();
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("output.deadband"), std::string::npos);
	}
}

TEST(TiltdConfig, HysteresisNotBelowTheAngleIsCorrected)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[alarm]\nchip=c\nline=l\nangle=2\nhysteresis=3\n", {}, w);
	ASSERT_EQ(w.size(), 1u);
	EXPECT_EQ(s.alarm.hysteresis, 1.0);
}

TEST(TiltdConfig, MissingFileGivesDefaultsSilently)
{
	std::vector<std::string> w;
	const settings s = load_settings("/nonexistent/tiltd.conf", {}, w);
	EXPECT_TRUE(w.empty());
	EXPECT_EQ(s, settings{});
}

TEST(TiltdConfig, ShippedExampleParsesCleanly)
{
	std::vector<std::string> w;
	const settings s = load_settings(TILT_SOURCE_DIR "/daemon/tiltd.conf", {}, w);
	EXPECT_TRUE(w.empty()) << w.front();
	EXPECT_EQ(s, settings{}) << "the example documents the defaults";
}
