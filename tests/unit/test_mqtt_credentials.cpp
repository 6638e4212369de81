// SPDX-License-Identifier: MIT
// Secrets from systemd credentials or paths: where a setting points, and the
// password file's first line.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "config.hpp"
#include "credentials.hpp"
#include "temp_dir.hpp"

using namespace tilt_mqtt;

TEST(MqttCredentials, BareNameIsInTheCredentialsDirectory)
{
	EXPECT_EQ(credential_path("mqtt-password", "/run/credentials/tilt-mqtt.service"),
		  "/run/credentials/tilt-mqtt.service/mqtt-password");
	EXPECT_EQ(credential_path("mqtt-password", "/run/creds/"), "/run/creds/mqtt-password");
	EXPECT_EQ(credential_path("/etc/tilt-mqtt/password", nullptr), "/etc/tilt-mqtt/password");
	EXPECT_EQ(credential_path("./password", nullptr), "./password");
}

TEST(MqttCredentials, BareNameWithoutSystemdSaysHowToGiveIt)
{
	try {
		(void)credential_path("mqtt-password", nullptr);
		FAIL() << "accepted";
	} catch (const config_error &e) {
		const std::string m = e.what();
		EXPECT_NE(m.find("$CREDENTIALS_DIRECTORY is not set"), std::string::npos) << m;
		EXPECT_NE(m.find("LoadCredential=mqtt-password:PATH"), std::string::npos) << m;
	}
	EXPECT_THROW((void)credential_path("..", "/run/creds"), config_error);
}

TEST(MqttCredentials, PasswordIsTheFirstLine)
{
	temp_dir d;
	const auto f = d / "password";
	std::ofstream(f) << "s3cret with spaces\nsecond line\n";
	EXPECT_EQ(read_password(f.string()), "s3cret with spaces");
	std::ofstream(f, std::ios::trunc) << "crlf\r\n";
	EXPECT_EQ(read_password(f.string()), "crlf");
	std::ofstream(f, std::ios::trunc) << "no-newline";
	EXPECT_EQ(read_password(f.string()), "no-newline");
}

TEST(MqttCredentials, EmptyOrMissingPasswordIsRefused)
{
	temp_dir d;
	const auto f = d / "password";
	std::ofstream(f) << "\nsecond\n";
	try {
		(void)read_password(f.string());
		FAIL() << "accepted";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("is empty"), std::string::npos) << e.what();
	}
	try {
		(void)read_password((d / "none").string());
		FAIL() << "accepted";
	} catch (const config_error &e) {
		EXPECT_NE(std::string(e.what()).find("none"), std::string::npos) << e.what();
	}
}
