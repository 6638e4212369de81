// SPDX-License-Identifier: MIT
// The offset tracker's state file: round trip, and every way a file can be wrong
// refused with a message that says which, leaving the tracker as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <zlib.h>

#include <nlohmann/json.hpp>

#include "temp_dir.hpp"
#include "tilt/error.hpp"
#include "tilt/offset_tracker_store.hpp"
#include "tilt/part_model.hpp"

using namespace tilt;
using ::testing::HasSubstr;

namespace {

offset_tracker learnt_tracker()
{
	offset_tracker t;
	noise_generator rng(3);
	for (int k = 0; k < 50; ++k) {
		const double p = rng.uniform(-0.17, 0.17), r = rng.uniform(-0.17, 0.17);
		stationary_period s;
		s.accel = {g_force(std::sin(p) + 0.004), g_force(-std::cos(p) * std::sin(r) - 0.003),
			   g_force(std::cos(p) * std::cos(r) + 0.006)};
		s.temperature = celsius(k % 2 ? 22.0 : 61.5);
		s.samples = 4000 + static_cast<std::uint64_t>(k);
		(void)t.add(s);
	}
	return t;
}

calibration some_calibration(const char *serial = "4711")
{
	calibration c;
	c.model = "adxc1501";
	c.serial = serial;
	c.steps = step_zero;
	c.axis[0].offset.c = 0.012;
	c.created = "2024-05-01T00:00:00Z";
	return c;
}

std::string read(const std::filesystem::path &p)
{
	std::ifstream in(p);
	std::stringstream s;
	s << in.rdbuf();
	return s.str();
}

void write(const std::filesystem::path &p, const std::string &text)
{
	std::ofstream(p) << text;
}

// Re-sign a modified document, so only the change under test is wrong.
std::string resigned(nlohmann::json doc)
{
	doc.erase("crc32");
	const std::string canonical = doc.dump();
	char buf[16];
	std::snprintf(buf, sizeof buf, "%08lx",
		      static_cast<unsigned long>(crc32(0L, reinterpret_cast<const Bytef *>(canonical.data()),
						       static_cast<uInt>(canonical.size()))));
	doc["crc32"] = buf;
	return doc.dump(1, '\t');
}

} // namespace

TEST(OffsetTrackerStore, RoundTripGivesTheSameCorrection)
{
	temp_dir dir;
	const auto t = learnt_tracker();
	const auto b = binding_for("adxc1501", "4711", some_calibration());
	save_tracker_state(dir / "offset_tracker.json", t, b);
	offset_tracker back;
	const auto r = load_tracker_state(dir / "offset_tracker.json", b, back);
	EXPECT_EQ(r.status, tracker_load_status::loaded);
	EXPECT_EQ(back.periods(), t.periods());
	EXPECT_EQ(back.periods_seen(), t.periods_seen());
	EXPECT_EQ(back.periods_used(), t.periods_used());
	for (double temp : {-40.0, 22.0, 40.0, 61.5, 105.0})
		EXPECT_EQ(back.at(celsius(temp)), t.at(celsius(temp))) << temp;
	EXPECT_TRUE(back.at(celsius(22.0))[2].tracked);
	// The text itself round-trips: saving the restored tracker writes the same file.
	EXPECT_EQ(tracker_to_json_text(back, b), read(dir / "offset_tracker.json"));
	EXPECT_EQ(dir.entries(), std::vector<std::string>{"offset_tracker.json"}); // no temp file left
}

TEST(OffsetTrackerStore, AMissingFileStartsAfresh)
{
	temp_dir dir;
	auto t = learnt_tracker();
	const auto r = load_tracker_state(dir / "none.json", binding_for("m", "s", some_calibration()), t);
	EXPECT_EQ(r.status, tracker_load_status::missing);
	EXPECT_EQ(t.periods_kept(), 0u);
}

TEST(OffsetTrackerStore, AnotherPartsStateIsRefusedNamingBoth)
{
	const auto t = learnt_tracker();
	const auto cal = some_calibration();
	const std::string text = tracker_to_json_text(t, binding_for("adxc1501", "4711", cal));
	offset_tracker into = learnt_tracker();
	try {
		(void)tracker_from_json_text(text, binding_for("adxc1501", "4712", cal), into, "state.json");
		FAIL() << "a foreign state was accepted";
	} catch (const store_error &e) {
		EXPECT_THAT(e.what(), HasSubstr("state.json: wrong part"));
		EXPECT_THAT(e.what(), HasSubstr("'4711'"));
		EXPECT_THAT(e.what(), HasSubstr("'4712'"));
	}
	EXPECT_EQ(into.periods(), t.periods()); // untouched
	// An unidentified part's state is not an identified part's, nor the reverse.
	EXPECT_THROW((void)tracker_from_json_text(text, binding_for("adxc1501", "", cal), into), store_error);
	EXPECT_THROW((void)tracker_from_json_text(text, binding_for("adxc1500", "4711", cal), into),
		     store_error);
	tracker_binding two = binding_for("adxc1501", "4711", cal);
	two.accel_axes = 2;
	EXPECT_THROW((void)tracker_from_json_text(text, two, into), store_error);
}

TEST(OffsetTrackerStore, AStateOfAnotherCalibrationIsNotUsed)
{
	const auto t = learnt_tracker();
	auto cal = some_calibration();
	const auto old_b = binding_for("adxc1501", "4711", cal);
	const std::string text = tracker_to_json_text(t, old_b);
	cal.axis[0].offset.c = 0.013; // recalibrated
	const auto new_b = binding_for("adxc1501", "4711", cal);
	EXPECT_NE(new_b.calibration_crc32, old_b.calibration_crc32);
	offset_tracker into = learnt_tracker();
	const auto r = tracker_from_json_text(text, new_b, into);
	EXPECT_EQ(r.status, tracker_load_status::other_calibration);
	EXPECT_EQ(r.calibration_crc32, old_b.calibration_crc32);
	EXPECT_EQ(into.periods_kept(), 0u);
	EXPECT_FALSE(into.at(celsius(22.0))[2].tracked);
}

TEST(OffsetTrackerStore, CorruptStatesAreRefusedWithTheReason)
{
	const auto b = binding_for("adxc1501", "4711", some_calibration());
	const std::string text = tracker_to_json_text(learnt_tracker(), b);
	const auto refused = [&](const std::string &bad, const char *why) {
		offset_tracker into = learnt_tracker();
		const auto before = into.periods();
		try {
			(void)tracker_from_json_text(bad, b, into, "s.json");
			ADD_FAILURE() << "accepted: " << why;
		} catch (const store_error &e) {
			EXPECT_THAT(e.what(), HasSubstr(why));
		}
		EXPECT_EQ(into.periods(), before) << why;
	};
	// One digit of one period changed: the checksum no longer matches.
	std::string flipped = text;
	const auto at = flipped.find("0.00");
	ASSERT_NE(at, std::string::npos);
	flipped[at + 3] = flipped[at + 3] == '1' ? '2' : '1';
	refused(flipped, "checksum mismatch");
	refused(text.substr(0, text.size() / 2), "JSON");
	refused("", "empty");
	refused("\xff\xfe", "not UTF-8");
	refused("[1, 2]", "not an offset tracker state");
	auto doc = nlohmann::json::parse(text);
	auto v2 = doc;
	v2["version"] = 2;
	refused(resigned(v2), "unsupported version 2");
	auto tag = doc;
	tag["format"] = "tilt-calibration";
	refused(resigned(tag), "wrong format tag");
	auto extra = doc;
	extra["bias"] = 1;
	refused(resigned(extra), "unknown field 'bias'");
	auto row = doc;
	row["periods"][0] = {22.0, 0.0, 0.0};
	refused(resigned(row), "periods[0]");
	auto big = doc;
	big["periods"][1][1] = 3.5;
	refused(resigned(big), "beyond the ±2 g range");
	auto zero = doc;
	zero["periods"][2][4] = 0;
	refused(resigned(zero), "samples");
	auto counts = doc;
	counts["periods_seen"] = 1;
	refused(resigned(counts), "periods_seen");
	auto missing = doc;
	missing.erase("serial");
	refused(resigned(missing), "'serial' is missing");
}

TEST(OffsetTrackerStore, AFileThatIsNotRegularIsRefusedAndASaveIsAtomic)
{
	temp_dir dir;
	const auto b = binding_for("adxc1501", "4711", some_calibration());
	std::filesystem::create_directory(dir / "d");
	offset_tracker t;
	EXPECT_THROW((void)load_tracker_state(dir / "d", b, t), store_error);
	EXPECT_THROW(save_tracker_state(dir / "d", learnt_tracker(), b), store_error);
	write(dir / "s.json", "previous");
	EXPECT_THROW(save_tracker_state(dir / "no" / "s.json", learnt_tracker(), b), store_error);
	EXPECT_EQ(read(dir / "s.json"), "previous");
}
