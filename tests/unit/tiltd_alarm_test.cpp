// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <chrono>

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
