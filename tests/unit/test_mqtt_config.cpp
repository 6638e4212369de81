// SPDX-License-Identifier: MIT
// tilt-mqtt's settings: defaults, every key, and each kind of bad file refused
// with the line and the reason; the shipped example parses to the defaults.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "config.hpp"
#include "temp_dir.hpp"

using namespace tilt_mqtt;

namespace {

std::string refusal(const std::string &text)
{
	try {
		(void)parse_settings(text, "gw17");
	} catch (const config_error &e) {
		return e.what();
	}
	return "(accepted)";
}

} // namespace

TEST(MqttConfig, DefaultsNameTheHost)
{
	const settings s = parse_settings("", "gw17");
	EXPECT_EQ(s.broker.host, "localhost");
	EXPECT_EQ(s.broker.port, 1883u);
	EXPECT_EQ(s.broker.client_id, "tilt-mqtt-gw17");
	EXPECT_EQ(s.broker.keepalive, 30u);
	EXPECT_TRUE(s.broker.username.empty());
	EXPECT_EQ(s.broker.reconnect_delay, 1u);
	EXPECT_EQ(s.broker.reconnect_delay_max, 60u);
	EXPECT_FALSE(s.tls.enabled());
	EXPECT_EQ(s.publish.prefix, "tilt/gw17");
	EXPECT_EQ(s.publish.qos, 1);
	EXPECT_TRUE(s.publish.retain);
	EXPECT_DOUBLE_EQ(s.publish.rate, 1.0);
	EXPECT_DOUBLE_EQ(s.publish.deadband, 0.05);
	EXPECT_DOUBLE_EQ(s.publish.temperature_deadband, 0.5);
	EXPECT_DOUBLE_EQ(s.publish.yaw_rate_deadband, 1.0);
	EXPECT_EQ(reading_topic(s.publish), "tilt/gw17/reading");
	EXPECT_EQ(status_topic(s.publish), "tilt/gw17/status");
}

TEST(MqttConfig, EveryKeyIsRead)
{
	const settings s = parse_settings(R"([broker]
host = broker.example.net
port = 8883
client_id = van-17
keepalive = 20
username = gateway
password_file = mqtt-password
reconnect_delay = 2
reconnect_delay_max = 120
[tls]
cafile = /etc/tilt-mqtt/ca.crt
certfile = /etc/tilt-mqtt/client.crt
keyfile = mqtt-client-key
[publish]
prefix = fleet/van-17 ; inline comment
qos = 2
retain = no
rate = 0.5
deadband = 0.2
temperature_deadband = 1.5
yaw_rate_deadband = 2
)",
					  "gw17");
	EXPECT_EQ(s.broker.host, "broker.example.net");
	EXPECT_EQ(s.broker.port, 8883u);
	EXPECT_EQ(s.broker.client_id, "van-17");
	EXPECT_EQ(s.broker.keepalive, 20u);
	EXPECT_EQ(s.broker.username, "gateway");
	EXPECT_EQ(s.broker.password_file, "mqtt-password");
	EXPECT_EQ(s.broker.reconnect_delay, 2u);
	EXPECT_EQ(s.broker.reconnect_delay_max, 120u);
	EXPECT_TRUE(s.tls.enabled());
	EXPECT_EQ(s.tls.cafile, "/etc/tilt-mqtt/ca.crt");
	EXPECT_EQ(s.tls.certfile, "/etc/tilt-mqtt/client.crt");
	EXPECT_EQ(s.tls.keyfile, "mqtt-client-key");
	EXPECT_EQ(s.publish.prefix, "fleet/van-17");
	EXPECT_EQ(s.publish.qos, 2);
	EXPECT_FALSE(s.publish.retain);
	EXPECT_DOUBLE_EQ(s.publish.rate, 0.5);
	EXPECT_DOUBLE_EQ(s.publish.deadband, 0.2);
	EXPECT_DOUBLE_EQ(s.publish.temperature_deadband, 1.5);
	EXPECT_DOUBLE_EQ(s.publish.yaw_rate_deadband, 2.0);
	EXPECT_EQ(status_topic(s.publish), "fleet/van-17/status");
}

TEST(MqttConfig, BadValuesAreRefusedWithLineKeyAndReason)
{
	EXPECT_EQ(refusal("[publish]\nqos = 3\n"), "config: line 2: [publish] qos=3: out of range 0..2");
	EXPECT_EQ(refusal("[broker]\n\nport = 0\n"), "config: line 3: [broker] port=0: out of range 1..65535");
	EXPECT_EQ(refusal("[broker]\nport = 18a3\n"),
		  "config: line 2: [broker] port=18a3: not a non-negative integer");
	EXPECT_EQ(refusal("[publish]\nrate = fast\n"), "config: line 2: [publish] rate=fast: not a number");
	EXPECT_EQ(refusal("[publish]\nrate = 0\n"), "config: line 2: [publish] rate=0: out of range 0.01..100");
	EXPECT_EQ(refusal("[publish]\nretain = maybe\n"),
		  "config: line 2: [publish] retain=maybe: not a boolean (yes/no, true/false, 1/0, on/off)");
	EXPECT_EQ(refusal("[broker]\nhost =\n"), "config: line 2: [broker] host=: must not be empty");
}

TEST(MqttConfig, TyposAndStructureAreRefused)
{
	EXPECT_EQ(refusal("[publish]\nrat = 2\n"), "config: line 2: unknown key 'rat' in [publish]");
	EXPECT_EQ(refusal("[mqtt]\nqos = 1\n"), "config: line 2: unknown section [mqtt]");
	EXPECT_EQ(refusal("qos = 1\n"), "config: line 1: 'qos' is outside any section");
	EXPECT_EQ(refusal("[publish]\nqos = 1\nqos = 2\n"), "config: line 3: [publish] qos is given twice");
	EXPECT_EQ(refusal("[publish]\njust words\n"),
		  "config: line 2: syntax error: 'just words' is neither [section] nor key = value");
	EXPECT_EQ(refusal("[publish\nqos = 1\n"), "config: line 1: syntax error in a section header");
	EXPECT_EQ(refusal(std::string("[publish]\nprefix = a\0b\n", 22)), "config: the file holds a NUL byte");
}

TEST(MqttConfig, TopicPrefixMustBeATopicName)
{
	EXPECT_EQ(topic_prefix_problem("fleet/van-17"), "");
	EXPECT_EQ(topic_prefix_problem("fleet/+/x"), "holds an MQTT wildcard (+ or #)");
	EXPECT_EQ(topic_prefix_problem("fleet/#"), "holds an MQTT wildcard (+ or #)");
	EXPECT_EQ(topic_prefix_problem("/fleet"), "must neither start nor end with '/'");
	EXPECT_EQ(topic_prefix_problem("fleet/"), "must neither start nor end with '/'");
	EXPECT_EQ(topic_prefix_problem(""), "must not be empty");
	EXPECT_EQ(topic_prefix_problem("fleet/\xff"), "is not valid UTF-8");
	EXPECT_EQ(refusal("[publish]\nprefix = tilt/#\n"),
		  "config: line 2: [publish] prefix=tilt/#: holds an MQTT wildcard (+ or #)");
	// A host name that cannot be a topic is no silent default.
	try {
		(void)parse_settings("", "a+b");
		FAIL() << "accepted";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("set prefix"), std::string::npos) << e.what();
	}
}

TEST(MqttConfig, SettingsThatOnlyGoTogether)
{
	EXPECT_EQ(refusal("[tls]\ncafile = /ca\ncertfile = /c\n"),
		  "config: [tls] certfile and keyfile go together (a client certificate and its key)");
	EXPECT_EQ(refusal("[tls]\ncertfile = /c\nkeyfile = k\n"),
		  "config: [tls] certfile needs cafile (TLS is on when cafile is set)");
	EXPECT_EQ(refusal("[broker]\npassword_file = p\n"),
		  "config: [broker] password_file is set but username is not");
	EXPECT_EQ(refusal("[broker]\nreconnect_delay = 10\nreconnect_delay_max = 5\n"),
		  "config: [broker] reconnect_delay_max=5 is below reconnect_delay=10");
}

TEST(MqttConfig, ShippedExampleIsTheDefaults)
{
	const settings s = load_settings(TILT_SOURCE_DIR "/daemon/tilt-mqtt/tilt-mqtt.conf", "gw17");
	EXPECT_EQ(s, parse_settings("", "gw17"));
}

TEST(MqttConfig, FilesAskedForByNameMustExist)
{
	temp_dir d;
	try {
		(void)load_settings((d / "missing.conf").string(), "gw17");
		FAIL() << "accepted";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("missing.conf"), std::string::npos) << e.what();
	}
	try {
		(void)load_settings(d.path().string(), "gw17");
		FAIL() << "accepted a directory";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
	}
	const auto f = d / "bad.conf";
	std::ofstream(f) << "[publish]\nqos = 7\n";
	try {
		(void)load_settings(f.string(), "gw17");
		FAIL() << "accepted";
	} catch (const config_error &e) {
		EXPECT_EQ(std::string(e.what()), f.string() + ": config: line 2: [publish] qos=7: out of range 0..2");
	}
}
