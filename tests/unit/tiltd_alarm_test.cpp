// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "alarm.hpp"
#include "gpio.hpp"
#include "publish_policy.hpp"

using namespace tiltd;

TEST(TiltdAlarm, AssertsBeyondTheAngleAndReleasesBelowTheHysteresis)
{
	slope_alarm a(8.0, 1.0);
	struct step {
		double pitch, roll;
		bool expect;
	} steps[] = {
		{0.0, 0.0, false}, {7.9, 0.0, false}, {8.1, 0.0, true}, {7.5, 0.0, true},
		{7.1, 0.0, true},  {6.9, 0.0, false}, {0.0, -8.5, true}, {0.0, -7.5, true},
		{0.0, 6.0, false}, {-9.0, 9.0, true},
	};
	for (const auto &s : steps)
		EXPECT_EQ(a.update(s.pitch, s.roll), s.expect) << s.pitch << ", " << s.roll;
}

TEST(TiltdAlarm, ExactlyAtTheAngleIsNotBeyond)
{
	slope_alarm a(5.0, 0.5);
	EXPECT_FALSE(a.update(5.0, 0.0));
	EXPECT_TRUE(a.update(5.0001, 0.0));
	EXPECT_TRUE(a.update(4.5, 0.0)); // not below 4.5
	EXPECT_FALSE(a.update(4.4999, 0.0));
}

TEST(TiltdAlarm, MissingReadingKeepsTheState)
{
	slope_alarm a(5.0, 0.5);
	EXPECT_TRUE(a.update(10.0, 0.0));
	EXPECT_TRUE(a.update(no_reading, no_reading));
	EXPECT_FALSE(a.update(0.0, 0.0));
	EXPECT_FALSE(a.update(no_reading, 30.0));
}

TEST(TiltdAlarm, NewThresholdsApplyToTheNextReading)
{
	slope_alarm a(10.0, 1.0);
	EXPECT_FALSE(a.update(6.0, 0.0));
	a.set_thresholds(5.0, 1.0);
	EXPECT_TRUE(a.update(6.0, 0.0));
}

TEST(TiltdButton, DebounceRefusesEdgesTooClose)
{
	using namespace std::chrono;
	const milliseconds d(50);
	EXPECT_TRUE(accept_press(nanoseconds(0), nanoseconds(0), false, d));
	EXPECT_FALSE(accept_press(milliseconds(1049), milliseconds(1000), true, d));
	EXPECT_TRUE(accept_press(milliseconds(1050), milliseconds(1000), true, d));
}

// A chip by label: a chip that cannot be opened is skipped, not fatal (the
// lookup of libgpiod 1.6 gave up on the first one, so an unprivileged tiltd
// on a board with root's chips beside the alarm chip found none). The VM
// suites open the emulator's real chip by label beside another (72 on arm64).
class TiltdGpioLookup : public ::testing::Test {
protected:
	void SetUp() override
	{
		char tmpl[] = "/tmp/tiltd-gpio-XXXXXX";
		ASSERT_NE(mkdtemp(tmpl), nullptr);
		dir_ = tmpl;
	}
	void TearDown() override { std::filesystem::remove_all(dir_); }
	std::string message_of(const std::string &spec)
	{
		try {
			(void)open_gpio_chip(spec, dir_);
		} catch (const std::system_error &e) {
			return e.what();
		}
		return "(opened)";
	}
	std::filesystem::path dir_;
};

TEST_F(TiltdGpioLookup, NoChipWithTheLabelNamesTheLabel)
{
	const std::string m = message_of("tilt-alarm-chip");
	EXPECT_NE(m.find("no GPIO chip labelled 'tilt-alarm-chip' in " + dir_.string()), std::string::npos) << m;
	EXPECT_EQ(m.find("could not be opened"), std::string::npos) << m;
}

TEST_F(TiltdGpioLookup, AChipThatCannotBeOpenedIsSkippedAndCounted)
{
	// Not character devices: opening them as a chip fails as for root's chip.
	for (const char *n : {"gpiochip0", "gpiochip2", "null"})
		std::ofstream(dir_ / n) << "x";
	const std::string m = message_of("tilt-alarm-chip");
	EXPECT_NE(m.find("no GPIO chip labelled 'tilt-alarm-chip'"), std::string::npos) << m;
	EXPECT_NE(m.find("(2 could not be opened, " + (dir_ / "gpiochip0").string() + ": "),
		  std::string::npos)
		<< m;
}

TEST_F(TiltdGpioLookup, ANameOrPathIsOpenedAsSuchNotLookedUpByLabel)
{
	std::ofstream(dir_ / "gpiochip7") << "x";
	EXPECT_THROW((void)open_gpio_chip("gpiochip7", dir_), std::system_error);
	EXPECT_THROW((void)open_gpio_chip((dir_ / "gpiochip7").string(), dir_), std::system_error);
	EXPECT_EQ(message_of("gpiochip7").find("labelled"), std::string::npos);
}
