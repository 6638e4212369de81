// SPDX-License-Identifier: MIT
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <functional>
#include <limits>
#include <fstream>
#include <sstream>
#include <thread>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <nlohmann/json.hpp>

#include "temp_dir.hpp"
#include "tilt/error.hpp"
#include "tilt/offset_tracker_store.hpp"
#include "tilt/store.hpp"

using namespace tilt;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

calibration sample_calibration()
{
	calibration c;
	c.model = "adxc1501";
	c.serial = "4711";
	c.accel_axes = 3;
	c.steps = step_six_position | step_temp_offset | step_temp_gain | step_linearity;
	c.reference_temperature = celsius(24.5);
	c.temperature_points = {celsius(-40.0), celsius(24.5), celsius(105.0)};
	c.axis[0].offset = {1.25e-6, -3.0e-5, 0.0131};
	c.axis[0].gain = {0.0, 1.0 / 3.0e5, 1.0273};
	c.axis[0].k2 = 0.0012;
	c.axis[0].k3 = -0.0031;
	c.axis[1].offset = {0.0, 0.0, -0.0077};
	c.axis[1].gain = {0.0, 0.0, 0.9811};
	c.axis[2].offset = {0.0, 0.0, 0.1 + 0.2}; // not exactly 0.3: must survive as is
	c.cross_axis[0][1] = 0.0021;
	c.cross_axis[2][0] = -0.0009;
	c.residual_rms = milli_g(0.42);
	c.residuals[0] = {{g_force(-1.0), milli_g(0.5)}, {g_force(0.0), milli_g(0.1)},
			  {g_force(1.0), milli_g(0.4)}};
	c.residuals[2] = {{g_force(1.0), milli_g(0.05)}};
	c.created = "2024-05-01T12:00:00Z";
	return c;
}

std::string slurp(const fs::path &p)
{
	std::ifstream in(p);
	std::stringstream ss;
	ss << in.rdbuf();
	return ss.str();
}

void spit(const fs::path &p, const std::string &text)
{
	std::ofstream(p, std::ios::trunc) << text;
}

// A valid file's JSON with one edit and a checksum that matches again: the
// checks behind the CRC get their turn.
std::string edited(const std::function<void(nlohmann::json &)> &edit)
{
	auto j = nlohmann::json::parse(to_json_text(sample_calibration()));
	j.erase("crc32");
	edit(j);
	const std::string canonical = j.dump();
	char crc[16];
	std::snprintf(crc, sizeof(crc), "%08lx",
		      crc32(0L, reinterpret_cast<const Bytef *>(canonical.data()),
			    static_cast<uInt>(canonical.size())));
	j["crc32"] = crc;
	return j.dump(1, '\t');
}

std::string refusal(const std::string &text, const std::optional<part_identity> &expect = std::nullopt)
{
	try {
		(void)from_json_text(text, expect, "cal.json");
	} catch (const store_error &e) {
		return e.what();
	}
	return "accepted";
}

// What to_json_text says when it refuses to write c ("written" when it does not).
std::string write_refusal(const calibration &c)
{
	try {
		(void)to_json_text(c);
	} catch (const store_error &e) {
		return e.what();
	}
	return "written";
}

} // namespace

TEST(Store, RoundTripIsExact)
{
	const calibration c = sample_calibration();
	const std::string text = to_json_text(c);
	EXPECT_EQ(from_json_text(text), c);
	EXPECT_EQ(to_json_text(from_json_text(text)), text);

	temp_dir d;
	const fs::path p = d.path() / "adxc1501-4711.json";
	save_calibration(p, c);
	EXPECT_EQ(load_calibration(p, "adxc1501", "4711"), c);
	EXPECT_EQ(slurp(p), text);
	EXPECT_EQ(fs::status(p).permissions() & fs::perms::all,
		  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
			  fs::perms::others_read);

	calibration two_axis;
	two_axis.model = "adxc1500";
	two_axis.accel_axes = 2;
	EXPECT_EQ(from_json_text(to_json_text(two_axis)), two_axis);
}

TEST(Store, FileLayoutIsTheDocumentedOne)
{
	const auto j = nlohmann::ordered_json::parse(to_json_text(sample_calibration()));
	EXPECT_EQ(j.begin().key(), "format");
	EXPECT_EQ(j["format"], "tilt-calibration");
	EXPECT_EQ(j["version"], 2);
	EXPECT_EQ(j["steps"], "temp-offset+temp-gain+six-position+linearity");
	EXPECT_EQ(j["axes"]["x"]["gain"]["c"], 1.0273);
	EXPECT_EQ(j["cross_axis"][0][1], 0.0021);
	EXPECT_EQ(j["residual_rms_mg"], 0.42);
	EXPECT_EQ(j["axes"]["x"]["residuals"][2]["expected_g"], 1.0);
	EXPECT_EQ(j["axes"]["x"]["residuals"][2]["rms_mg"], 0.4);
	EXPECT_FALSE(j["axes"]["y"].contains("residuals")); // none: not written
	EXPECT_EQ(j["axes"]["z"]["residuals"].size(), 1u);
	EXPECT_EQ(j["crc32"].get<std::string>().size(), 8u);
	EXPECT_EQ((--j.end()).key(), "crc32");
}

TEST(Store, MissingAndEmptyFilesAreRefused)
{
	temp_dir d;
	try {
		(void)load_calibration(d.path() / "none.json", "adxc1501", "1");
		FAIL() << "a missing file was accepted";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("does not exist"));
		EXPECT_THAT(e.what(), HasSubstr("none.json"));
	}
	spit(d.path() / "empty.json", "");
	try {
		(void)load_calibration(d.path() / "empty.json", "adxc1501", "1");
		FAIL() << "an empty file was accepted";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("empty.json: file is empty"));
	}
	EXPECT_THAT(refusal("  \n"), HasSubstr("file is empty"));
}

TEST(Store, TruncatedAndInvalidJsonNameThePosition)
{
	const std::string text = to_json_text(sample_calibration());
	const std::string cut = refusal(text.substr(0, text.size() / 2));
	EXPECT_THAT(cut, HasSubstr("truncated JSON at line"));
	EXPECT_THAT(cut, HasSubstr("cal.json"));

	std::string bad = text;
	bad.insert(bad.find("\"model\""), "@");
	const std::string msg = refusal(bad);
	EXPECT_THAT(msg, HasSubstr("invalid JSON at line 4, column 2"));

	EXPECT_THAT(refusal("[1, 2]"), HasSubstr("not a calibration: the JSON is array"));
}

TEST(Store, FormatVersionAndChecksumAreChecked)
{
	EXPECT_THAT(refusal(edited([](auto &j) { j["format"] = "tilt-capture"; })),
		    HasSubstr("wrong format tag: expected \"format\": \"tilt-calibration\", found \"tilt-capture\""));
	EXPECT_THAT(refusal(edited([](auto &j) { j.erase("format"); })),
		    HasSubstr("wrong format tag"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["version"] = 3; })),
		    HasSubstr("unsupported version 3 (supported: 1…2)"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["version"] = 0; })),
		    HasSubstr("unsupported version 0"));

	// A changed value without a new checksum: damage or a hand edit.
	std::string text = to_json_text(sample_calibration());
	text.replace(text.find("1.0273"), 6, "1.0274");
	const std::string msg = refusal(text);
	EXPECT_THAT(msg, HasSubstr("checksum mismatch: stored crc32 "));
	EXPECT_THAT(msg, HasSubstr(", computed "));

	// Whitespace and key order are not part of the checksum.
	const auto j = nlohmann::json::parse(to_json_text(sample_calibration()));
	EXPECT_EQ(from_json_text(j.dump()), sample_calibration());
}

TEST(Store, WrongPartIsRefused)
{
	const std::string text = to_json_text(sample_calibration());
	EXPECT_EQ(refusal(text, part_identity{"adxc1500", "4711"}),
		  "cal.json: wrong part: calibration is for model 'adxc1501', this part is 'adxc1500'");
	EXPECT_EQ(refusal(text, part_identity{"adxc1501", "4712"}),
		  "cal.json: wrong part: calibration is for serial '4711', this part is '4712'");
	EXPECT_EQ(refusal(text, part_identity{"adxc1501", "4711"}), "accepted");
	// Without a part (inspection) nothing is checked.
	EXPECT_EQ(refusal(text), "accepted");
}

// The same rule as tilt/part_identity.hpp, through the store: each combination
// of identified (a serial) and unidentified calibration and part.
TEST(Store, PartIdentityCombinations)
{
	const std::string identified = to_json_text(sample_calibration());
	const std::string unidentified = edited([](auto &j) {
		j["model"] = "";
		j["serial"] = "";
	});
	const std::string unidentified_model = edited([](auto &j) { j["serial"] = ""; });
	// Identified on an unidentified part: refused, the calibration's serial named.
	EXPECT_EQ(refusal(identified, part_identity{}),
		  "cal.json: wrong part: calibration is for serial '4711', this part has no serial to "
		  "check it against");
	EXPECT_THAT(refusal(identified, part_identity{"adxc1501", ""}),
		    HasSubstr("wrong part: calibration is for serial '4711'"));
	// Unidentified on an identified part: refused, no longer "fits any serial".
	EXPECT_THAT(refusal(unidentified, part_identity{"adxc1501", "9999"}),
		    HasSubstr("wrong part: calibration was made on an unidentified part (no serial), "
			      "this part is '9999'"));
	EXPECT_THAT(refusal(unidentified_model, part_identity{"adxc1501", "9999"}),
		    HasSubstr("wrong part: calibration was made on an unidentified part"));
	// Unidentified on unidentified: accepted (the caller warns).
	EXPECT_EQ(refusal(unidentified, part_identity{}), "accepted");
	EXPECT_EQ(refusal(unidentified, part_identity{"adxc1501", ""}), "accepted");
	EXPECT_EQ(refusal(unidentified_model, part_identity{}), "accepted");
	EXPECT_THAT(refusal(unidentified_model, part_identity{"lis3dh", ""}),
		    HasSubstr("wrong part: calibration is for model 'adxc1501', this part is 'lis3dh'"));

	temp_dir d;
	const fs::path p = d.path() / "cal.json";
	spit(p, unidentified);
	EXPECT_EQ(load_calibration(p, "", "").serial, "");
	try {
		(void)load_calibration(p, "adxc1501", "4711");
		ADD_FAILURE() << "an unidentified calibration was loaded for serial 4711";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr(p.string() + ": wrong part: "));
	}
}

TEST(Store, IncompleteFilesNameTheField)
{
	EXPECT_THAT(refusal(edited([](auto &j) { j.erase("model"); })),
		    HasSubstr("incomplete: field 'model' is missing"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["y"]["gain"].erase("b"); })),
		    HasSubstr("incomplete: field 'axes.y.gain.b' is missing"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["k2"] = "0.1"; })),
		    HasSubstr("incomplete: field 'axes.x.k2' must be a number, found string"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"].erase("z"); })),
		    HasSubstr("incomplete: field 'axes.z' is missing"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["cross_axis"][1] = {1.0, 0.0}; })),
		    HasSubstr("'cross_axis[1]' must be an array of 3 numbers"));
	auto unsigned_file = nlohmann::json::parse(to_json_text(sample_calibration()));
	unsigned_file.erase("crc32");
	EXPECT_THAT(refusal(unsigned_file.dump()), HasSubstr("incomplete: field 'crc32' is missing"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["accel_axes"] = 2.5; })),
		    HasSubstr("'accel_axes' must be an integer, found number"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["magic"] = 1; })),
		    HasSubstr("unknown field 'magic'"));
}

TEST(Store, VersionOneFilesAreReadWithoutResidualPoints)
{
	// A file written before the residual points: version 1, none per axis; it
	// loads as it did, and the accuracy counts its residual_rms everywhere.
	const std::string v1 = edited([](auto &j) {
		j["version"] = 1;
		for (const char *a : {"x", "y", "z"})
			j["axes"][a].erase("residuals");
	});
	calibration expected = sample_calibration();
	expected.residuals = {};
	EXPECT_EQ(from_json_text(v1), expected);
	EXPECT_NEAR(from_json_text(v1).residual_near(0, g_force(0.0)).value(), 0.42, 1e-12);
	// Written back, it is a version 1 file again, with the same content and checksum.
	const std::string again = to_json_text(from_json_text(v1));
	EXPECT_EQ(nlohmann::json::parse(again)["version"], 1);
	EXPECT_EQ(nlohmann::json::parse(again), nlohmann::json::parse(v1));
	// Byte for byte what the writer made before version 2: the CRC-32 of the text
	// the version 1 writer produced for this calibration (4a19733e, its "crc32"
	// field a02916a3). The offset tracker is bound to a calibration by that CRC,
	// so a tracker's state survives the upgrade.
	EXPECT_EQ(calibration_fingerprint(expected), "4a19733e");
	EXPECT_EQ(nlohmann::json::parse(again)["crc32"], "a02916a3");
	// The points are not part of version 1.
	EXPECT_THAT(refusal(edited([](auto &j) { j["version"] = 1; })),
		    HasSubstr("unknown field 'axes.x.residuals' (not part of format version 1)"));
}

TEST(Store, BadResidualPointsAreRefused)
{
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"] = 1; })),
		    HasSubstr("field 'axes.x.residuals' must be an array, found number"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"][0] = 1; })),
		    HasSubstr("field 'axes.x.residuals[0]' must be an object, found number"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"][0].erase("rms_mg"); })),
		    HasSubstr("field 'axes.x.residuals[0].rms_mg' is missing"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"][0]["n"] = 3; })),
		    HasSubstr("unknown field 'axes.x.residuals[0].n'"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"][1]["rms_mg"] = -0.1; })),
		    HasSubstr("axes.x.residuals[1].rms_mg is -0.1 (expected 0…1000)"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"][1]["expected_g"] = 3.0; })),
		    HasSubstr("axes.x.residuals[1].expected_g is 3 (expected |v| <= 2)"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["residuals"][1]["expected_g"] = -1.0; })),
		    HasSubstr("axes.x.residuals[1].expected_g is -1 (expected ascending, above -1)"));
	calibration two_axis;
	two_axis.model = "adxc1500";
	two_axis.accel_axes = 2;
	two_axis.residuals[2] = {{g_force(1.0), milli_g(0.1)}};
	EXPECT_THAT(write_refusal(two_axis), HasSubstr("axes.z.residuals given for an axis the "
						       "part does not have (accel_axes 2)"));
	EXPECT_THAT(refusal(edited([](auto &j) {
			    auto &r = j["axes"]["y"]["residuals"];
			    for (int k = 0; k < 257; ++k)
				    r.push_back({{"expected_g", k / 200.0}, {"rms_mg", 0.1}});
		    })),
		    HasSubstr("axes.y.residuals has 257 points (expected at most 256)"));
}

TEST(Store, ValuesOutOfRangeAreRefused)
{
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["gain"]["c"] = 0.0; })),
		    HasSubstr("value out of range: axes.x.gain.c is 0 (a gain must be > 0)"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["gain"]["c"] = -1.0; })),
		    HasSubstr("axes.x.gain.c is -1 (a gain must be > 0)"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["y"]["gain"]["c"] = 40.0; })),
		    HasSubstr("value out of range: axes.y.gain spans"));
	// A gain fine at the reference but absurd at the cold end.
	EXPECT_THAT(refusal(edited([](auto &j) { j["axes"]["x"]["gain"]["b"] = 0.02; })),
		    HasSubstr("axes.x.gain spans"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["accel_axes"] = 4; })),
		    HasSubstr("value out of range: accel_axes is 4 (must be 2 or 3)"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["steps"] = "flip+magic"; })),
		    HasSubstr("unknown calibration step 'magic'"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["residual_rms_mg"] = -1.0; })),
		    HasSubstr("residual_rms_mg is -1"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["cross_axis"][0][0] = 0.0; })),
		    HasSubstr("cross_axis[0][0] is 0"));

	// JSON has no NaN, but an overflowing literal reads as infinity.
	std::string text = edited([](auto &j) { j["axes"]["x"]["k3"] = 12345.0; });
	text.replace(text.find("12345.0"), 7, "1e999");
	EXPECT_THAT(refusal(text), HasSubstr("not a finite number"));

	// And nothing of the kind is ever written.
	calibration c = sample_calibration();
	c.axis[1].offset.b = std::numeric_limits<double>::quiet_NaN();
	EXPECT_THAT(write_refusal(c), HasSubstr("refusing to store the calibration: value out of "
						"range: axes.y.offset_g.b is not a finite number"));
	temp_dir d;
	EXPECT_THROW(save_calibration(d.path() / "c.json", c), store_error);
	EXPECT_TRUE(d.entries().empty());
}

TEST(Store, SaveReplacesAtomicallyAndLeavesNoTempFile)
{
	temp_dir d;
	const fs::path p = d.path() / "cal.json";
	calibration c = sample_calibration();
	save_calibration(p, c);
	c.axis[0].offset.c = 0.02;
	save_calibration(p, c);
	EXPECT_EQ(load_calibration(p, "adxc1501", "4711"), c);
	EXPECT_EQ(d.entries(), std::vector<std::string>{"cal.json"});
}

// A write that fails half way (here the file size limit, a real EFBIG from the
// kernel) leaves the old calibration in place and no temp file behind.
TEST(Store, FailedWriteKeepsTheOldFile)
{
	temp_dir d;
	const fs::path p = d.path() / "cal.json";
	const calibration old = sample_calibration();
	save_calibration(p, old);
	const std::string before = slurp(p);

	calibration next = old;
	next.created = std::string(8192, 'x'); // longer than the limit below
	const auto previous = std::signal(SIGXFSZ, SIG_IGN);
	rlimit saved{};
	ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
	rlimit small = saved;
	small.rlim_cur = 4096;
	ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
	std::string msg;
	try {
		save_calibration(p, next);
	} catch (const store_error &e) {
		msg = e.what();
	}
	::setrlimit(RLIMIT_FSIZE, &saved);
	std::signal(SIGXFSZ, previous);

	EXPECT_THAT(msg, HasSubstr("cannot save calibration to "));
	EXPECT_THAT(msg, HasSubstr("write: File too large"));
	EXPECT_EQ(slurp(p), before);
	EXPECT_EQ(d.entries(), std::vector<std::string>{"cal.json"});
}

TEST(Store, SaveIntoAMissingDirectoryFails)
{
	temp_dir d;
	try {
		save_calibration(d.path() / "no" / "such" / "cal.json", sample_calibration());
		FAIL() << "saved into a missing directory";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("cannot create a temp file"));
		EXPECT_THAT(e.what(), HasSubstr("No such file or directory"));
	}
	EXPECT_TRUE(d.entries().empty());
}

TEST(Store, SaveIntoAReadOnlyDirectoryKeepsTheOldFile)
{
	temp_dir d;
	const fs::path p = d.path() / "cal.json";
	save_calibration(p, sample_calibration());
	const std::string before = slurp(p);
	fs::permissions(d.path(), fs::perms::owner_read | fs::perms::owner_exec);
	if (::access(d.path().c_str(), W_OK) == 0) {
		fs::permissions(d.path(), fs::perms::owner_all);
		GTEST_SKIP() << "running with CAP_DAC_OVERRIDE: a read-only directory is writable "
				"(FailedWriteKeepsTheOldFile covers the failure path)";
	}
	calibration next = sample_calibration();
	next.axis[0].offset.c = 0.5;
	EXPECT_THROW(save_calibration(p, next), store_error);
	fs::permissions(d.path(), fs::perms::owner_all);
	EXPECT_EQ(slurp(p), before);
	EXPECT_EQ(d.entries(), std::vector<std::string>{"cal.json"});
}

// Readers racing a writer see the old or the new calibration, never a torn one.
TEST(Store, ConcurrentReadersNeverSeeAPartialFile)
{
	temp_dir d;
	const fs::path p = d.path() / "cal.json";
	calibration a = sample_calibration();
	calibration b = a;
	b.created = std::string(20000, 'b'); // several pages: a torn write would show
	b.axis[0].offset.c = -0.01;
	save_calibration(p, a);

	std::atomic<bool> stop{false};
	std::atomic<int> reads{0}, bad{0};
	std::vector<std::thread> readers;
	for (int r = 0; r < 2; ++r) {
		readers.emplace_back([&] {
			while (!stop) {
				try {
					const calibration c = load_calibration(p, "adxc1501", "4711");
					if (!(c == a) && !(c == b))
						++bad;
				} catch (const store_error &) {
					++bad;
				}
				++reads;
			}
		});
	}
	for (int k = 0; k < 200; ++k)
		save_calibration(p, k % 2 ? a : b);
	while (reads < 200)
		std::this_thread::yield();
	stop = true;
	for (auto &t : readers)
		t.join();
	EXPECT_EQ(bad, 0);
	EXPECT_GE(reads, 200);
	EXPECT_EQ(d.entries(), std::vector<std::string>{"cal.json"});
}

// ---------------------------------------------------------------- steps label

// Regression: "steps": "" with six-position coefficients showed "uncalibrated" while
// the coefficients were applied.
TEST(StoreSteps, CoefficientsWithoutTheirStepAreRefused)
{
	const std::string msg = refusal(edited([](auto &j) { j["steps"] = ""; }));
	EXPECT_THAT(msg, HasSubstr("steps \"uncalibrated\" do not match the coefficients"));
	EXPECT_THAT(msg, HasSubstr("axes.x.offset_g.c holds an offset"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["steps"] = "uncalibrated"; })),
		    HasSubstr("do not match the coefficients"));
	// Each kind of coefficient needs the step that fits it.
	EXPECT_THAT(refusal(edited([](auto &j) { j["steps"] = "temp-offset+temp-gain+flip+linearity"; })),
		    HasSubstr("cross_axis[0][1] holds a cross-axis term, which only six-position can fit"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["steps"] = "temp-offset+temp-gain+six-position"; })),
		    HasSubstr("axes.x.k2/k3 holds a nonlinearity, which only linearity can fit"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["steps"] = "temp-offset+six-position+linearity"; })),
		    HasSubstr("axes.x.gain.a/b holds a gain tempco"));
	EXPECT_THAT(refusal(edited([](auto &j) { j["steps"] = "temp-gain+six-position+linearity"; })),
		    HasSubstr("axes.x.offset_g.a/b holds an offset tempco"));
}

// Regression: a label claiming more than the coefficients hold gave a too-small Accuracy.
TEST(StoreSteps, StepsWithoutTheirCoefficientsAreRefused)
{
	auto zero_k = [](auto &j) {
		for (const char *a : {"x", "y", "z"})
			j["axes"][a]["k2"] = j["axes"][a]["k3"] = 0.0;
	};
	EXPECT_THAT(refusal(edited(zero_k)),
		    HasSubstr("linearity is claimed but the coefficients hold no nonlinearity terms"));
	auto identity_cross = [](auto &j) {
		j["cross_axis"] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
	};
	EXPECT_THAT(refusal(edited(identity_cross)),
		    HasSubstr("six-position is claimed but the coefficients hold no cross-axis terms"));
	// The same file labelled by what it holds is fine.
	EXPECT_EQ(refusal(edited([&](auto &j) {
			  identity_cross(j);
			  zero_k(j);
			  j["steps"] = "flip+temp-offset+temp-gain";
		  })),
		  "accepted");
	auto flat_gain = [](auto &j) {
		for (const char *a : {"x", "y", "z"})
			j["axes"][a]["gain"] = {{"a", 0.0}, {"b", 0.0}, {"c", 1.0}};
	};
	EXPECT_THAT(refusal(edited([&](auto &j) {
			    flat_gain(j);
			    j["steps"] = "temp-offset+six-position+linearity";
		    })),
		    HasSubstr("six-position is claimed but the coefficients hold no gain (gain.c) other than 1"));
	EXPECT_THAT(refusal(edited([&](auto &j) {
			    identity_cross(j);
			    flat_gain(j);
			    zero_k(j);
			    j["steps"] = "zero+temp-offset+temp-gain";
		    })),
		    HasSubstr("temp-gain is claimed"));
}

TEST(StoreSteps, NothingInconsistentIsWritten)
{
	calibration c = sample_calibration();
	c.steps = 0;
	try {
		(void)to_json_text(c);
		FAIL() << "an unlabelled calibration was stored";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("refusing to store the calibration: steps \"uncalibrated\""));
	}
	calibration zero;
	zero.model = "adxc1500";
	zero.accel_axes = 2;
	zero.steps = step_zero;
	EXPECT_THROW((void)to_json_text(zero), store_error); // claims an offset it lacks
	zero.axis[1].offset.c = 0.01;
	EXPECT_EQ(from_json_text(to_json_text(zero)), zero);
	// Axes the part does not have are not looked at.
	calibration two = zero;
	two.axis[2].offset.c = 0.5;
	EXPECT_EQ(from_json_text(to_json_text(two)).axis[2].offset.c, 0.5);
}

// ---------------------------------------------------------------- outside input

TEST(StoreInput, NonUtf8IsAClearError)
{
	std::string text = to_json_text(sample_calibration());
	text.replace(text.find("4711"), 4, "47\xff" "1");
	const std::string msg = refusal(text);
	EXPECT_THAT(msg, HasSubstr("cal.json: not UTF-8 text at line"));
	EXPECT_THAT(msg, HasSubstr(": 0xff (a calibration file is JSON, which is UTF-8)"));
	EXPECT_THAT(msg, ::testing::Not(HasSubstr("json.exception")));

	calibration c = sample_calibration();
	c.serial = "47\xc3";
	try {
		(void)to_json_text(c);
		FAIL() << "a non-UTF-8 serial was stored";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("field 'serial' is not UTF-8 text (byte 2 is 0xc3)"));
		EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("json.exception")));
	}
	c = sample_calibration();
	c.model = "adxc\xff";
	EXPECT_THROW((void)to_json_text(c), store_error);
}

namespace {

std::string load_refusal(const fs::path &p)
{
	try {
		(void)load_calibration(p, "adxc1501", "4711");
	} catch (const store_error &e) {
		return e.what();
	}
	return "accepted";
}

} // namespace

// Regression: tiltd's startup blocked forever on a calibration that was a FIFO.
TEST(StoreInput, FifoIsRefusedWithoutBlocking)
{
	temp_dir d;
	ASSERT_EQ(::mkfifo((d.path() / "cal.json").c_str(), 0600), 0);
	::alarm(30); // blocking would kill the test rather than hang it
	const std::string msg = load_refusal(d.path() / "cal.json");
	::alarm(0);
	EXPECT_THAT(msg, HasSubstr("cannot read calibration file " + (d.path() / "cal.json").string() +
				   ": it is a FIFO, not a regular file"));
}

// Regression: /dev/zero as the calibration ended in std::bad_alloc.
TEST(StoreInput, DevicesAndHugeFilesAreRefused)
{
	temp_dir d;
	fs::create_symlink("/dev/zero", d.path() / "zero.json");
	EXPECT_THAT(load_refusal(d.path() / "zero.json"), HasSubstr("it is a character device"));
	std::string big = to_json_text(sample_calibration());
	big.insert(big.size() - 2, std::string(max_calibration_bytes, ' '));
	spit(d.path() / "big.json", big);
	EXPECT_THAT(load_refusal(d.path() / "big.json"), HasSubstr("larger than the 1 MiB limit"));
	fs::create_directory(d.path() / "dir.json");
	EXPECT_THAT(load_refusal(d.path() / "dir.json"), HasSubstr("dir.json: it is a directory"));
}

// Regression: calibrate -o / export renamed over anything, devices included.
TEST(StoreInput, SaveRefusesAFifoOrADeviceLink)
{
	temp_dir d;
	ASSERT_EQ(::mkfifo((d.path() / "fifo").c_str(), 0600), 0);
	fs::create_symlink("/dev/null", d.path() / "null");
	for (const char *name : {"fifo", "null"}) {
		try {
			save_calibration(d.path() / name, sample_calibration());
			FAIL() << "saved over " << name;
		} catch (const store_error &e) {
			EXPECT_THAT(e.what(), HasSubstr("cannot save calibration to " +
							(d.path() / name).string() + ": it is a "));
			EXPECT_THAT(e.what(), HasSubstr("not a regular file"));
		}
	}
	EXPECT_TRUE(fs::is_fifo(fs::symlink_status(d.path() / "fifo")));
	EXPECT_TRUE(fs::is_symlink(d.path() / "null"));
	EXPECT_EQ(d.entries().size(), 2u);
}
