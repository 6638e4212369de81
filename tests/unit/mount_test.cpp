// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "tilt/error.hpp"
#include "tilt/inclination.hpp"
#include "tilt/mount.hpp"

using namespace tilt;

TEST(Mount, ParsesTheIioFormat)
{
	const auto m = parse_mount_matrix("0, 1, 0; -1, 0, 0; 0, 0, 1");
	EXPECT_EQ(m[0][1], 1.0);
	EXPECT_EQ(m[1][0], -1.0);
	EXPECT_EQ(m[2][2], 1.0);
	EXPECT_EQ(parse_mount_matrix("1,0,0;0,1,0;0,0,1\n"), identity3);
	EXPECT_EQ(format_mount_matrix(m), "0, 1, 0; -1, 0, 0; 0, 0, 1");
	EXPECT_EQ(parse_mount_matrix(format_mount_matrix(m)), m);
	const auto r = parse_mount_matrix("0.707107, 0, 0.707107; 0, 1, 0; -0.707107, 0, 0.707107");
	EXPECT_NEAR(r[0][0], 0.707107, 1e-12);
}

TEST(Mount, RefusesMalformedOrNonRotationMatrices)
{
	for (const char *bad : {"", "1, 0, 0; 0, 1, 0", "1, 0, 0; 0, 1, 0; 0, 0, 1; 1",
				"1 0 0; 0 1 0; 0 0 1", "1, 0, 0; 0, 1, 0; 0, 0, x",
				"2, 0, 0; 0, 1, 0; 0, 0, 1",   // a scale
				"-1, 0, 0; 0, 1, 0; 0, 0, 1",  // a mirror
				"1, 0, 0; 0, 1, 0; 0, 0, nan"})
		EXPECT_THROW((void)parse_mount_matrix(bad), error) << bad;
}

TEST(Mount, MapsSensorToVehicleFrame)
{
	// The sensor is mounted turned 90° about z: sensor y points forward.
	const auto m = parse_mount_matrix("0, 1, 0; -1, 0, 0; 0, 0, 1");
	// Vehicle nose up 10°: the sensor's y axis (forward) reads sin 10°.
	const double s = std::sin(10 * std::numbers::pi / 180), c = std::cos(10 * std::numbers::pi / 180);
	const std::array<g_force, 3> sensor{g_force(0), g_force(s), g_force(c)};
	const auto v = to_vehicle(m, sensor);
	EXPECT_NEAR(v[0].value(), s, 1e-15);
	EXPECT_NEAR(v[1].value(), 0.0, 1e-15);
	const auto a = tri_axis_attitude(v);
	EXPECT_NEAR(a.pitch.value(), 10.0, 1e-9);
	EXPECT_NEAR(a.roll.value(), 0.0, 1e-9);
	// Without the mount matrix the same reading would be a roll.
	EXPECT_NEAR(tri_axis_attitude(sensor).roll.value(), 10.0, 1e-9);
}

TEST(Mount, RotationHelpers)
{
	const auto r = rotation_about(axis_y, degrees(30));
	EXPECT_TRUE(is_rotation(r, 1e-12));
	const auto rt = multiply(r, transpose(r));
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j)
			EXPECT_NEAR(rt[i][j], i == j ? 1.0 : 0.0, 1e-15);
	const auto z90 = rotation_about(axis_z, degrees(90));
	const auto v = to_vehicle(z90, {g_force(1), g_force(0), g_force(0)});
	EXPECT_NEAR(v[1].value(), 1.0, 1e-15);
}
