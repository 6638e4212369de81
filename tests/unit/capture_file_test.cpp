// SPDX-License-Identifier: MIT
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include <unistd.h>

#include "tilt/capture_file.hpp"
#include "tilt/error.hpp"

using namespace tilt;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

namespace {

const std::string header = "time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n";

std::vector<sample> parse(const std::string &text, capture_metadata *meta = nullptr,
			  unsigned *axes = nullptr)
{
	std::istringstream in(text);
	capture_reader r(in, "cap.csv");
	std::vector<sample> out;
	sample s;
	while (r.next(s))
		out.push_back(s);
	if (meta)
		*meta = r.metadata();
	if (axes)
		*axes = r.accel_axes();
	return out;
}

std::string refusal(const std::string &text)
{
	try {
		(void)parse(text);
	} catch (const csv_error &e) {
		return e.what();
	}
	return "accepted";
}

sample make(std::chrono::nanoseconds t, double x, double y, double z, double w, double temp,
	    unsigned axes = 3)
{
	sample s;
	s.time = t;
	s.accel = {g_force(x), g_force(y), g_force(axes == 3 ? z : 0.0)};
	s.accel_axes = axes;
	s.yaw_rate = deg_per_s(w);
	s.temperature = celsius(temp);
	return s;
}

bool same(const sample &a, const sample &b)
{
	return a.time == b.time && a.accel == b.accel && a.accel_axes == b.accel_axes &&
	       a.yaw_rate == b.yaw_rate && a.temperature == b.temperature;
}

} // namespace

TEST(CaptureFile, WriteThenReadIsExact)
{
	capture_metadata meta;
	meta.model = "adxc1501";
	meta.serial = "sim-00000000000000aa";
	meta.position = "+x";
	meta.rate_hz = 1000.0;
	meta.extra = {{"operator", "io"}};
	std::vector<sample> in;
	for (int k = 0; k < 500; ++k)
		in.push_back(make(std::chrono::nanoseconds(1'000'000LL * k + 3'600'000'000'000LL),
				  0.1 + k * 1e-7, -1.0 / 3.0, 0.98 + 1.0 / 16384.0 * k, 0.0125 * k,
				  25.0 + 0.004 * k));
	std::ostringstream out;
	capture_writer w(out, meta);
	for (const auto &s : in)
		w.write(s);
	w.close();

	capture_metadata got;
	unsigned axes = 0;
	const auto back = parse(out.str(), &got, &axes);
	ASSERT_EQ(back.size(), in.size());
	for (std::size_t k = 0; k < in.size(); ++k)
		EXPECT_TRUE(same(back[k], in[k])) << "row " << k;
	EXPECT_EQ(axes, 3u);
	EXPECT_EQ(got.model, meta.model);
	EXPECT_EQ(got.serial, meta.serial);
	EXPECT_EQ(got.position, "+x");
	EXPECT_EQ(got.rate_hz, 1000.0);
	EXPECT_EQ(got.extra, meta.extra);
	EXPECT_THAT(out.str(), HasSubstr("# model=adxc1501\n"));
	EXPECT_THAT(out.str(), HasSubstr("\n3600.000000000,0.1,"));
}

TEST(CaptureFile, TwoAxisPartLeavesAccelZEmpty)
{
	std::ostringstream out;
	capture_writer w(out, {"adxc1500", "", "", 0.0, {}}, 2);
	w.write(make(0ms, 0.5, 0.25, 0.0, 1.0, 30.0, 2));
	w.write(make(1ms, 0.5, 0.25, 0.0, 1.0, 30.0, 2));
	w.close();
	EXPECT_THAT(out.str(), HasSubstr("\n0.000000000,0.5,0.25,,1,30\n"));
	unsigned axes = 0;
	const auto back = parse(out.str(), nullptr, &axes);
	ASSERT_EQ(back.size(), 2u);
	EXPECT_EQ(axes, 2u);
	EXPECT_EQ(back[1].accel_axes, 2u);
	EXPECT_EQ(back[1].accel[2].value(), 0.0);
}

TEST(CaptureFile, ColumnsInAnyOrderCrlfAndBlankLines)
{
	const auto back = parse("# free text, not metadata\r\n"
				"temp_c,time_s,anglvel_z_dps,accel_z_g,accel_y_g,accel_x_g\r\n"
				"21.5, 0.5 ,-2,+1,0.25,0.125\r\n"
				"\r\n"
				"21.5,0.75,-2,1,0.25,0.125\r\n");
	ASSERT_EQ(back.size(), 2u);
	EXPECT_EQ(back[0].time, 500ms);
	EXPECT_EQ(back[0].accel[0].value(), 0.125);
	EXPECT_EQ(back[0].accel[2].value(), 1.0);
	EXPECT_EQ(back[0].yaw_rate.value(), -2.0);
	EXPECT_EQ(back[1].temperature.value(), 21.5);
}

TEST(CaptureFile, EmptyFileAndMissingHeader)
{
	EXPECT_THAT(refusal(""), HasSubstr("cap.csv: file is empty; expected the header "
					   "'time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c'"));
	EXPECT_THAT(refusal("# model=adxc1501\n# rate_hz=1000\n"),
		    HasSubstr("cap.csv:2: missing header: the file ends before it"));
	EXPECT_THAT(refusal("# model=adxc1501\n0.0,0.1,0.2,0.9,0,25\n"),
		    HasSubstr("cap.csv:2: missing header: this line holds data"));
}

TEST(CaptureFile, HeaderColumnsAreChecked)
{
	EXPECT_THAT(refusal("time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps\n"),
		    HasSubstr("cap.csv:1: missing column 'temp_c'"));
	EXPECT_THAT(refusal("time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c,pressure_hpa\n"),
		    HasSubstr("cap.csv:1: column 7 ('pressure_hpa'): unknown column"));
	EXPECT_THAT(refusal("time_s,accel_x_g,accel_x_g,accel_z_g,anglvel_z_dps,temp_c\n"),
		    HasSubstr("cap.csv:1: column 3 ('accel_x_g'): duplicated column (first is column 2)"));
	EXPECT_THAT(refusal("time_s,accel_x_mg,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n"),
		    HasSubstr("column 2 ('accel_x_mg'): wrong unit 'mg', expected accel_x_g (acceleration in g)"));
	EXPECT_THAT(refusal("time_ms,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n"),
		    HasSubstr("column 1 ('time_ms'): wrong unit 'ms', expected time_s"));
	EXPECT_THAT(refusal("time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_rad,temp_c\n"),
		    HasSubstr("wrong unit 'rad', expected anglvel_z_dps"));
}

TEST(CaptureFile, BadRowsNameLineAndColumn)
{
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,0,25\n0.001,0.1,abc,0.9,0,25\n"),
		    HasSubstr("cap.csv:3: column 3 (accel_y_g): expected a number (acceleration in g), got 'abc'"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2x,0.9,0,25\n"),
		    HasSubstr("cap.csv:2: column 3 (accel_y_g): expected a number"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,25\n"),
		    HasSubstr("cap.csv:2: 5 fields, expected 6 as in the header"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,0,25,7\n"),
		    HasSubstr("cap.csv:2: 7 fields, expected 6"));
	EXPECT_THAT(refusal(header + ",0.1,0.2,0.9,0,25\n"),
		    HasSubstr("column 1 (time_s): expected a number (time in s), got an empty field"));
	EXPECT_THAT(refusal(header + "0,nan,0.2,0.9,0,25\n"),
		    HasSubstr("cap.csv:2: column 2 (accel_x_g): 'nan' is not a finite number"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,-inf,25\n"),
		    HasSubstr("column 5 (anglvel_z_dps): '-inf' is not a finite number"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,0,1e999\n"),
		    HasSubstr("column 6 (temp_c): '1e999' is not a finite number"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,0,25\n# late comment\n"),
		    HasSubstr("cap.csv:3: comment after the header"));
	EXPECT_THAT(refusal("# rate_hz=fast\n" + header),
		    HasSubstr("cap.csv:1: rate_hz: expected a positive number of Hz, got 'fast'"));
}

TEST(CaptureFile, TimeMustRiseStrictly)
{
	EXPECT_THAT(refusal(header + "0.002,0,0,1,0,25\n0.001,0,0,1,0,25\n"),
		    HasSubstr("cap.csv:3: column 1 (time_s): time 0.001000000 s is not after the "
			      "previous row's 0.002000000 s (time must rise strictly)"));
	EXPECT_THAT(refusal(header + "0.001,0,0,1,0,25\n0.001,0,0,1,0,25\n"),
		    HasSubstr("cap.csv:3: column 1 (time_s): time 0.001000000 s is not after"));
}

TEST(CaptureFile, OptionalColumnsAreAllOrNothing)
{
	EXPECT_THAT(refusal(header + "0,0.1,0.2,,0,25\n0.001,0.1,0.2,0.9,0,25\n"),
		    HasSubstr("cap.csv:3: column 4 (accel_z_g): present here but empty in the first row"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,0,25\n0.001,0.1,0.2,,0,25\n"),
		    HasSubstr("cap.csv:3: column 4 (accel_z_g): empty here but present in the first row"));
	EXPECT_THAT(refusal(header + "0,0.1,0.2,0.9,0,25\n0.001,0.1,0.2,0.9,0,\n"),
		    HasSubstr("column 6 (temp_c): empty here but present"));
	EXPECT_THAT(refusal("# model=adxc1500\n" + header + "0,0.1,0.2,0.9,0,25\n"),
		    HasSubstr("cap.csv:3: column 4 (accel_z_g): given, but the file's model=adxc1500"));
	EXPECT_EQ(refusal(header + "0,0.1,0.2,,,\n0.001,0.1,0.2,,,\n"), "accepted");
}

TEST(CaptureFile, FilesOnDisk)
{
	const auto dir = std::filesystem::temp_directory_path();
	const auto path = dir / ("tilt-capture-" + std::to_string(::getpid()) + ".csv");
	{
		capture_writer w(path, {"adxc1501", "7", "-x", 1000.0, {}});
		w.write(make(0ms, -1.0, 0.0, 0.0, 0.0, 25.0));
		w.close();
	}
	capture_metadata meta;
	const auto back = read_capture(path, &meta);
	std::filesystem::remove(path);
	ASSERT_EQ(back.size(), 1u);
	EXPECT_EQ(back[0].accel[0].value(), -1.0);
	EXPECT_EQ(meta.position, "-x");

	try {
		(void)read_capture(dir / "tilt-no-such-capture.csv");
		FAIL() << "a missing file was read";
	} catch (const csv_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("tilt-no-such-capture.csv: cannot open capture file"));
	}
	EXPECT_THROW(capture_writer(dir / "no-such-dir" / "x.csv", {}), csv_error);
}

TEST(CaptureFile, ErrorsQuoteFieldsShortAndEscaped)
{
	// A 1 MB field is named by its beginning and its length, not echoed whole.
	const std::string huge(1 << 20, '7');
	const std::string why = refusal(header + "0,0.1,x" + huge + ",0.9,0,25\n");
	EXPECT_LT(why.size(), 300u) << why.size();
	EXPECT_THAT(why, HasSubstr("cap.csv:2: column 3 (accel_y_g): expected a number"));
	EXPECT_THAT(why, HasSubstr("(1048577 bytes)"));
	// Control bytes reach no terminal: an escape sequence and a NUL are spelled out.
	const std::string ctl = refusal(header + std::string("0,0.1,\x1b[2J\0,0.9,0,25\n", 21));
	EXPECT_THAT(ctl, HasSubstr("got '\\x1b[2J\\x00'"));
	EXPECT_EQ(ctl.find('\x1b'), std::string::npos);
	EXPECT_THAT(refusal("time_s,accel_x_g,accel\ny_g,accel_z_g,anglvel_z_dps,temp_c\n"),
		    HasSubstr("column 3 ('accel'): unknown column"));
	EXPECT_THAT(refusal("# rate_hz=\x07\n" + header), HasSubstr("got '\\x07'"));
}
