// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <sys/stat.h>

#include "config.hpp"
#include "dummy_scenario.hpp"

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

TEST(TiltdConfig, ShippedExampleParsesCleanly)
{
	std::vector<std::string> w;
	const settings s = load_settings(TILT_SOURCE_DIR "/daemon/tiltd.conf", {}, w);
	EXPECT_TRUE(w.empty()) << w.front();
	EXPECT_EQ(s, settings{}) << "the example documents the defaults";
}

namespace {

bool any_has(const std::vector<std::string> &w, const std::string &a, const std::string &b = "")
{
	for (const auto &m : w)
		if (m.find(a) != std::string::npos && m.find(b) != std::string::npos)
			return true;
	return false;
}

// A file in a fresh temporary directory, removed with it.
struct temp_dir {
	std::string path;
	temp_dir()
	{
		char tmpl[] = "/tmp/tiltd-config-test.XXXXXX";
		path = mkdtemp(tmpl);
	}
	~temp_dir() { std::filesystem::remove_all(path); }
	std::string write(const std::string &name, const std::string &text) const
	{
		const std::string p = path + "/" + name;
		std::ofstream(p, std::ios::binary) << text;
		return p;
	}
};

} // namespace

TEST(TiltdConfig, UnknownSectionsAndKeysWarnNamingTheLine)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[output]\npublsh_rate = 5\ndeadband = 0.2\n"
					    "[sensr]\nbackend = dummy\n",
					    {}, w);
	EXPECT_TRUE(any_has(w, "line 2", "unknown key 'publsh_rate' in [output]")) << w.size();
	EXPECT_TRUE(any_has(w, "line 4", "unknown section [sensr]"));
	EXPECT_EQ(w.size(), 2u) << "one warning for the section, not one per key";
	EXPECT_EQ(s.deadband, 0.2);
	EXPECT_EQ(s.backend, backend_kind::iio) << "a key of an unknown section is not applied";
	w.clear();
	(void)resolve_settings("sample_rate = 5\n", {}, w);
	EXPECT_TRUE(any_has(w, "line 1", "outside any section"));
}

TEST(TiltdConfig, ARepeatedKeyKeepsTheLaterValueAndWarns)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("[output]\ndeadband = 0.2\npublish_rate = 4\n"
					    "deadband = 0.3\n",
					    {}, w);
	EXPECT_EQ(s.deadband, 0.3);
	EXPECT_EQ(s.publish_rate, 4.0);
	ASSERT_EQ(w.size(), 1u);
	EXPECT_TRUE(any_has(w, "line 4", "deadband is given again (first on line 2)")) << w.front();
}

TEST(TiltdConfig, ANulByteLosesOnlyItsLine)
{
	std::vector<std::string> w;
	const std::string text = std::string("[output]") + '\0' +
				 "\ndeadband = 0.2\n[output]\npublish_rate = 4" + '\0' +
				 "x\naveraging = 50\n";
	const settings s = resolve_settings(text, {}, w);
	EXPECT_TRUE(any_has(w, "line 1", "NUL byte"));
	EXPECT_TRUE(any_has(w, "line 4", "NUL byte"));
	EXPECT_TRUE(any_has(w, "line 2", "outside any section"));
	EXPECT_EQ(s.deadband, settings{}.deadband);
	EXPECT_EQ(s.publish_rate, settings{}.publish_rate);
	EXPECT_EQ(s.averaging, 50u);
}

TEST(TiltdConfig, ABadSectionHeaderAndALongLineAreNamed)
{
	std::vector<std::string> w;
	// Lines far over inih's default 200-byte buffer are read whole, not split.
	const std::string comment = "# " + std::string(1000, 'c') + "\n";
	const settings s = resolve_settings("[output]\n" + comment + "deadband = 0.2\n[alarm\n"
					    "averaging = 7\n  publish_rate = 3\n",
					    {}, w);
	EXPECT_TRUE(any_has(w, "line 4", "syntax error in section header '[alarm'")) << w.size();
	EXPECT_EQ(w.size(), 1u) << w.front();
	EXPECT_EQ(s.deadband, 0.2);
	EXPECT_EQ(s.averaging, 7u) << "the keys stay in the section before the bad header";
	EXPECT_EQ(s.publish_rate, 3.0) << "an indented key is a key, not a continuation";
}

TEST(TiltdConfig, CommentsAndByteOrderMark)
{
	std::vector<std::string> w;
	const settings s = resolve_settings("\xef\xbb\xbf[output] \r\n; c\n# c\n deadband = 0.25 ; why\r\n",
					    {}, w);
	EXPECT_TRUE(w.empty()) << w.front();
	EXPECT_EQ(s.deadband, 0.25);
}

TEST(TiltdConfig, ValuesInWarningsAreEscapedAndShort)
{
	std::vector<std::string> w;
	(void)resolve_settings("[output]\ndeadband = \x1b[31m" + std::string(5000, 'x') + "\n", {}, w);
	ASSERT_EQ(w.size(), 1u);
	EXPECT_LT(w.front().size(), 200u);
	EXPECT_EQ(w.front().find('\x1b'), std::string::npos);
	EXPECT_NE(w.front().find("\\x1b[31m"), std::string::npos) << w.front();
}

TEST(TiltdConfig, ANamedFileMustExistAndBeARegularFile)
{
	std::vector<std::string> w;
	temp_dir d;
	try {
		(void)load_settings(d.path + "/missing.conf", {}, w);
		FAIL() << "a missing --config was accepted";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("missing.conf does not exist"), std::string::npos)
			<< e.what();
	}
	try {
		(void)load_settings(d.path, {}, w);
		FAIL() << "a directory was accepted as the config";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("not a regular file (a directory)"), std::string::npos)
			<< e.what();
	}
	const std::string big = d.write("big.conf", std::string(max_config_bytes + 1, '#'));
	EXPECT_THROW((void)load_settings(big, {}, w), config_error);
	const std::string ok = d.write("ok.conf", "[output]\ndeadband = 0.4\n");
	EXPECT_EQ(load_settings(ok, {}, w).deadband, 0.4);
	EXPECT_TRUE(w.empty());
}

TEST(TiltdConfig, TheNullDeviceIsAnEmptyConfiguration)
{
	// --config=/dev/null is the usual way to say "no file": every default, no warning.
	std::vector<std::string> w;
	EXPECT_EQ(load_settings("/dev/null", {}, w), settings{});
	EXPECT_TRUE(w.empty()) << w.front();
	// Also under another name (a symlink to it), and the command line still applies.
	temp_dir d;
	const std::string link = d.path + "/null.conf";
	std::filesystem::create_symlink("/dev/null", link);
	EXPECT_EQ(load_settings(link, {{"output.deadband", "0.5"}}, w).deadband, 0.5);
	EXPECT_TRUE(w.empty());
}

TEST(TiltdConfig, OtherDevicesAndFifosAreRefused)
{
	std::vector<std::string> w;
	for (const char *dev : {"/dev/zero", "/dev/full", "/dev/urandom"}) {
		if (!std::filesystem::is_character_file(dev))
			continue;
		try {
			(void)load_settings(dev, {}, w);
			ADD_FAILURE() << dev << " was accepted as the config";
		} catch (const config_error &e) {
			EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos)
				<< e.what();
		}
	}
	temp_dir d;
	const std::string fifo = d.path + "/fifo.conf";
	ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
	try {
		(void)load_settings(fifo, {}, w); // would block here if it were opened
		ADD_FAILURE() << "a FIFO was accepted as the config";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
	}
	EXPECT_TRUE(w.empty());
}

TEST(TiltdConfig, TheDefaultPathMayBeAbsent)
{
	// Without --config tiltd reads /etc/tiltd/tiltd.conf, which need not exist.
	if (std::filesystem::exists(default_config_path))
		GTEST_SKIP() << default_config_path << " exists on this machine";
	std::vector<std::string> w;
	EXPECT_EQ(load_settings(default_config_path, {}, w), settings{});
	EXPECT_TRUE(w.empty());
}

TEST(TiltdConfig, ABadDummyScenarioIsRefusedWhenGiven)
{
	for (const char *bad : {"bogus=1", "axes=5", "axes=2.0", "pitch=nan", "pitch=inf", "pitch=91",
				"roll=1e999", "temp=-300", "vibration=0.1@nan", "duration=-1",
				"loss=1e300", "temps=25/nan", "gravity=0:0:1e9"}) {
		std::vector<std::string> w;
		try {
			(void)resolve_settings("", {{"sensor.dummy_scenario", bad}}, w);
			ADD_FAILURE() << bad << " accepted on the command line";
		} catch (const config_error &e) {
			EXPECT_NE(std::string(e.what()).find("dummy scenario"), std::string::npos)
				<< bad << ": " << e.what();
		}
		const settings s = resolve_settings(std::string("[sensor]\ndummy_scenario = ") + bad + "\n",
						    {}, w);
		EXPECT_EQ(s.dummy_scenario, "") << bad;
		EXPECT_TRUE(any_has(w, "line 2", "dummy scenario")) << bad;
	}
	std::vector<std::string> w;
	EXPECT_EQ(resolve_settings("", {{"sensor.dummy_scenario", "pitch=5,roll=-3,axes=2,temp=85"}}, w)
			  .dummy_scenario,
		  "pitch=5,roll=-3,axes=2,temp=85");
	const auto c = parse_dummy_scenario("pitch=5,vibration=0.3@30,duration=2", 1, 0.0);
	EXPECT_EQ(c.start.pitch.value(), 5.0);
	ASSERT_TRUE(c.duration.has_value());
	EXPECT_EQ(*c.duration, std::chrono::seconds(2));
}
