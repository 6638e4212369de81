// SPDX-License-Identifier: MIT
// The rate limit's grid and the reconnect backoff, on given times.
#include <chrono>

#include <gtest/gtest.h>

#include "backoff.hpp"
#include "rate_limit.hpp"

using namespace tilt_mqtt;
using namespace std::chrono_literals;

TEST(MqttRateLimit, NeverTwoInOnePeriod)
{
	rate_limit r(2.0); // 500 ms
	EXPECT_TRUE(r.take(10s));
	EXPECT_FALSE(r.take(10s + 100ms));
	EXPECT_FALSE(r.take(10s + 499ms));
	EXPECT_EQ(r.next_slot(), 10s + 500ms);
	EXPECT_TRUE(r.take(10s + 500ms));
	// Late by 200 ms: the grid stays (next at 11.0 s, not 11.2 s).
	EXPECT_TRUE(r.take(11s + 200ms));
	EXPECT_EQ(r.next_slot(), 11s + 500ms);
	// A whole period missed: the grid restarts at the late message.
	EXPECT_TRUE(r.take(20s + 100ms));
	EXPECT_EQ(r.next_slot(), 20s + 600ms);
}

TEST(MqttRateLimit, CountOverAWindowIsBounded)
{
	rate_limit r(5.0);
	int sent = 0;
	// Offers every 10 ms for 10 s: 5/s, so 50 (the first at t = 0).
	for (auto t = 0ms; t < 10s; t += 10ms)
		sent += r.take(t);
	EXPECT_EQ(sent, 50);
}

TEST(MqttBackoff, DoublesToTheMaximumAndStartsOver)
{
	backoff b(1s, 10s);
	EXPECT_EQ(b.next(), 1s);
	EXPECT_EQ(b.next(), 2s);
	EXPECT_EQ(b.next(), 4s);
	EXPECT_EQ(b.next(), 8s);
	EXPECT_EQ(b.next(), 10s);
	EXPECT_EQ(b.next(), 10s);
	b.reset();
	EXPECT_EQ(b.next(), 1s);
}
