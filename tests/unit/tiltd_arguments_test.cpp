// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "arguments.hpp"
#include "bus_errors.hpp"

using namespace tiltd;

namespace {
// The error a call gets: its D-Bus name and message.
template <class F>
std::pair<std::string, std::string> refusal(F &&f)
{
	try {
		f();
	} catch (const bus_error &e) {
		return {e.name(), e.what()};
	}
	return {};
}
} // namespace

TEST(TiltdArguments, PositionsAreAccepted)
{
	EXPECT_EQ(parse_capture_position("level").where, tilt::position::kind::level);
	EXPECT_EQ(parse_capture_position("+x").where, tilt::position::kind::x_up);
	EXPECT_EQ(parse_capture_position("-z").where, tilt::position::kind::z_down);
	const auto a = parse_capture_position("angle:30");
	EXPECT_EQ(a.where, tilt::position::kind::angle);
	EXPECT_DOUBLE_EQ(a.angle.value(), 30.0);
}

TEST(TiltdArguments, BadPositionIsNamed)
{
	for (const char *bad : {"sideways", "", "angle:", "angle:91", "angle:x", "+w"}) {
		const auto [name, msg] = refusal([&] { (void)parse_capture_position(bad); });
		EXPECT_EQ(name, error_invalid_argument) << bad;
		EXPECT_EQ(msg.rfind("position: ", 0), 0u) << msg;
	}
}

TEST(TiltdArguments, SampleCountLimits)
{
	EXPECT_NO_THROW(check_capture_samples(16));
	EXPECT_NO_THROW(check_capture_samples(100000));
	for (unsigned bad : {0u, 15u, 100001u, 4000000000u}) {
		const auto [name, msg] = refusal([&] { check_capture_samples(bad); });
		EXPECT_EQ(name, error_invalid_argument);
		EXPECT_NE(msg.find("samples: " + std::to_string(bad)), std::string::npos) << msg;
		EXPECT_NE(msg.find("16..100000"), std::string::npos) << msg;
	}
}

TEST(TiltdArguments, ComputeMethods)
{
	EXPECT_EQ(parse_compute_method("auto"), tilt::calibration_method::automatic);
	EXPECT_EQ(parse_compute_method("zero"), tilt::calibration_method::zero);
	EXPECT_EQ(parse_compute_method("flip"), tilt::calibration_method::flip);
	EXPECT_EQ(parse_compute_method("six-position"), tilt::calibration_method::six_position);
	const auto [name, msg] = refusal([] { (void)parse_compute_method("magic"); });
	EXPECT_EQ(name, error_invalid_argument);
	EXPECT_EQ(msg.rfind("method: ", 0), 0u) << msg;
}
