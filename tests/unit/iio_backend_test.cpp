// SPDX-License-Identifier: MIT
// What of the libiio backend can be checked without a device: channel roles, device
// selection, mount matrix parsing, unit conversion and URI errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tilt/error.hpp"
#include "tilt/iio_backend.hpp"

using namespace tilt;

TEST(IioChannels, AdxcScanOrderMapsEveryRole)
{
	const std::vector<iio_channel_desc> ch = {
		{"accel_x"}, {"accel_y"}, {"accel_z"}, {"anglvel_z"}, {"temp"}, {"timestamp"}};
	const auto m = match_iio_channels(ch);
	EXPECT_EQ(m.accel[0], 0);
	EXPECT_EQ(m.accel[1], 1);
	EXPECT_EQ(m.accel[2], 2);
	EXPECT_EQ(m.anglvel_z, 3);
	EXPECT_EQ(m.temp, 4);
	EXPECT_EQ(m.timestamp, 5);
	EXPECT_TRUE(m.usable());
	EXPECT_EQ(m.accel_axes(), 3u);
}

TEST(IioChannels, TwoAxisPartWithoutOptionalChannels)
{
	const auto m = match_iio_channels({{"accel_y"}, {"voltage0"}, {"accel_x"}});
	EXPECT_EQ(m.accel[0], 2);
	EXPECT_EQ(m.accel[1], 0);
	EXPECT_EQ(m.accel[2], -1);
	EXPECT_EQ(m.anglvel_z, -1);
	EXPECT_EQ(m.temp, -1);
	EXPECT_EQ(m.timestamp, -1);
	EXPECT_EQ(m.accel_axes(), 2u);
}

TEST(IioChannels, ImuLayoutIgnoresOtherAxesAndOutputs)
{
	// An IMU like bmi160/st_lsm6dsx: gyro x/y/z, accel x/y/z, an output channel.
	const std::vector<iio_channel_desc> ch = {
		{"anglvel_x"}, {"anglvel_y"}, {"anglvel_z"}, {"accel_x"},	     {"accel_y"},
		{"accel_z"},   {"temp0"},     {"timestamp"}, {"accel_x", false, true}};
	const auto m = match_iio_channels(ch);
	EXPECT_EQ(m.anglvel_z, 2);
	EXPECT_EQ(m.accel[0], 3);
	EXPECT_EQ(m.temp, 6);
	EXPECT_EQ(m.timestamp, 7);
}

TEST(IioChannels, NonBufferedChannelsDoNotCount)
{
	const auto m = match_iio_channels({{"accel_x", true, false}, {"accel_y", true, false}});
	EXPECT_FALSE(m.usable());
	EXPECT_EQ(m.accel_axes(), 0u);
	EXPECT_FALSE(match_iio_channels({{"temperature"}, {"accel_x"}}).usable());
	EXPECT_EQ(match_iio_channels({{"temperature"}}).temp, -1);
}

TEST(IioDevice, SelectorMatchesNameLabelOrId)
{
	EXPECT_TRUE(iio_device_matches("adxc1501", "adxc1501", "", "iio:device0"));
	EXPECT_TRUE(iio_device_matches("chassis", "adxc1501", "chassis", "iio:device0"));
	EXPECT_TRUE(iio_device_matches("iio:device3", "bmi160", "", "iio:device3"));
	EXPECT_FALSE(iio_device_matches("adxc1500", "adxc1501", "chassis", "iio:device0"));
	EXPECT_FALSE(iio_device_matches("", "", "", ""));
}

TEST(IioMountMatrix, ParsesTheAbiFormat)
{
	const auto m = iio_mount_matrix("0, 1, 0; -1, 0, 0; 0, 0, 1\n");
	EXPECT_EQ(m[0][0], 0.0);
	EXPECT_EQ(m[0][1], 1.0);
	EXPECT_EQ(m[1][0], -1.0);
	EXPECT_EQ(m[2][2], 1.0);
	const auto r = iio_mount_matrix("0.70710678,-0.70710678,0;0.70710678,0.70710678,0;0,0,1");
	EXPECT_DOUBLE_EQ(r[0][1], -0.70710678);
	EXPECT_DOUBLE_EQ(r[2][2], 1.0);
	EXPECT_EQ(iio_mount_matrix("1, 0, 0; 0, 1, 0; 0, 0, 1"), identity3);
	// A device without the attribute reads as the identity.
	EXPECT_EQ(iio_mount_matrix(""), identity3);
	EXPECT_EQ(iio_mount_matrix("\n"), identity3);
}

TEST(IioMountMatrix, RefusesMalformedText)
{
	EXPECT_THROW((void)iio_mount_matrix("1, 0, 0; 0, 1, 0"), backend_error);
	EXPECT_THROW((void)iio_mount_matrix("1, 0, 0; 0, 1, 0; 0, 0, 1; 1"), backend_error);
	EXPECT_THROW((void)iio_mount_matrix("1 0 0; 0 1 0; 0 0 1"), backend_error);
	EXPECT_THROW((void)iio_mount_matrix("1, 0, 0, 0; 1, 0; 0, 0, 1"), backend_error);
	EXPECT_THROW((void)iio_mount_matrix("1, x, 0; 0, 1, 0; 0, 0, 1"), backend_error);
	// A mirrored mount would flip the sign of an angle silently.
	EXPECT_THROW((void)iio_mount_matrix("-1, 0, 0; 0, 1, 0; 0, 0, 1"), backend_error);
	try {
		(void)iio_mount_matrix("1, 0");
		FAIL();
	} catch (const backend_error &e) {
		EXPECT_NE(std::string(e.what()).find("mount matrix"), std::string::npos);
	}
}

TEST(IioUnits, AdxcScalesGiveGDegreesPerSecondAndCelsius)
{
	// The scales of the ADXC150x driver (docs/chip.md §4).
	const iio_scaling accel{9.80665 / 16384.0, 0.0};
	EXPECT_NEAR(iio_accel_to_g(16384, accel).value(), 1.0, 1e-12);
	EXPECT_NEAR(iio_accel_to_g(-8192, accel).value(), -0.5, 1e-12);

	const iio_scaling gyro{(std::numbers::pi / 180.0) / 80.0, 0.0};
	EXPECT_NEAR(iio_anglvel_to_dps(800, gyro).value(), 10.0, 1e-9);
	EXPECT_NEAR(iio_anglvel_to_dps(-24000, gyro).value(), -300.0, 1e-9);

	// 0 LSB = 25 °C, 0.004 °C/LSB: scale 4 m°C, offset 6250 LSB.
	const iio_scaling temp{4.0, 6250.0};
	EXPECT_NEAR(iio_temp_to_celsius(0, temp).value(), 25.0, 1e-12);
	EXPECT_NEAR(iio_temp_to_celsius(2500, temp).value(), 35.0, 1e-12);
	EXPECT_NEAR(iio_temp_to_celsius(-12500, temp).value(), -25.0, 1e-12);
}

TEST(IioUnits, OffsetIsAddedBeforeScale)
{
	const iio_scaling s{0.5, -10.0};
	EXPECT_DOUBLE_EQ(s.apply(30.0), 10.0);
	EXPECT_NEAR(iio_accel_to_g(10.0 + 2.0 * standard_gravity, s).value(), 1.0, 1e-12);
}

TEST(IioBackend, BadUriIsAClearBackendError)
{
	iio_options o;
	o.uri = "nosuchbackend:whatever";
	try {
		iio_backend b(o);
		FAIL() << "opened " << b.info().description;
	} catch (const backend_error &e) {
		const std::string msg = e.what();
		EXPECT_NE(msg.find("nosuchbackend:whatever"), std::string::npos) << msg;
		EXPECT_NE(msg.find("cannot open IIO context"), std::string::npos) << msg;
	}
}

TEST(IioBackend, MissingDeviceIsNamed)
{
	// The local context exists on any Linux box (possibly with no devices); a
	// device with this name does not.
	iio_options o;
	o.uri = "local:";
	o.device = "no-such-accelerometer";
	try {
		iio_backend b(o);
		FAIL() << "opened " << b.info().description;
	} catch (const backend_error &e) {
		const std::string msg = e.what();
		// Either the context cannot be made here (no sysfs IIO) or the device
		// is reported by the name asked for.
		EXPECT_TRUE(msg.find("no-such-accelerometer") != std::string::npos ||
			    msg.find("cannot open IIO context 'local:'") != std::string::npos)
			<< msg;
	}
}
