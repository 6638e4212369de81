// SPDX-License-Identifier: MIT
// The rule that binds a calibration to its part: every combination of identified
// (a serial) and unidentified (none) calibration and part, and the models.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "temp_dir.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/calibration.hpp"
#include "tilt/capture.hpp"
#include "tilt/capture_file.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"
#include "tilt/part_identity.hpp"
#include "tilt/pipeline.hpp"
#include "tilt/replay_backend.hpp"
#include "tilt/store.hpp"

using namespace tilt;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {
const part_identity part_a{"adxc1501", "A"};
const part_identity part_b{"adxc1501", "B"};
const part_identity unidentified{};
const part_identity unidentified_adxc1501{"adxc1501", ""};
} // namespace

TEST(PartIdentity, IdentifiedOnTheSamePartMatches)
{
	const auto c = check_part_identity(part_a, part_a);
	EXPECT_EQ(c.verdict, identity_verdict::match);
	EXPECT_TRUE(c.usable());
	EXPECT_EQ(c.reason, "");
}

TEST(PartIdentity, IdentifiedOnAnotherSerialIsRefusedNamingBoth)
{
	const auto c = check_part_identity(part_a, part_b);
	EXPECT_EQ(c.verdict, identity_verdict::refused);
	EXPECT_FALSE(c.usable());
	EXPECT_EQ(c.reason, "calibration is for serial 'A', this part is 'B'");
}

TEST(PartIdentity, IdentifiedOnAnUnidentifiedPartIsRefused)
{
	for (const auto &part : {unidentified, unidentified_adxc1501}) {
		const auto c = check_part_identity(part_a, part);
		EXPECT_EQ(c.verdict, identity_verdict::refused) << describe(part);
		EXPECT_EQ(c.reason, "calibration is for serial 'A', this part has no serial to check it against");
	}
}

TEST(PartIdentity, UnidentifiedOnAnIdentifiedPartIsRefused)
{
	// Nothing shows the calibration was made on this part, so it is not used:
	// a swapped part must never inherit a slope.
	for (const auto &cal : {unidentified, unidentified_adxc1501}) {
		const auto c = check_part_identity(cal, part_b);
		EXPECT_EQ(c.verdict, identity_verdict::refused) << describe(cal);
		EXPECT_THAT(c.reason, HasSubstr("made on an unidentified part (no serial), this part is 'B'"));
	}
}

TEST(PartIdentity, UnidentifiedOnAnUnidentifiedPartIsUsableButUnverifiable)
{
	for (const auto &cal : {unidentified, unidentified_adxc1501})
		for (const auto &part : {unidentified, unidentified_adxc1501}) {
			const auto c = check_part_identity(cal, part);
			EXPECT_EQ(c.verdict, identity_verdict::unverifiable)
				<< describe(cal) << " on " << describe(part);
			EXPECT_TRUE(c.usable());
			EXPECT_THAT(c.reason, HasSubstr("cannot verify the part"));
		}
}

TEST(PartIdentity, KnownModelsMustAgree)
{
	// Even an equal serial does not make an adxc1500 calibration fit an adxc1501.
	const auto c = check_part_identity({"adxc1500", "A"}, part_a);
	EXPECT_EQ(c.verdict, identity_verdict::refused);
	EXPECT_EQ(c.reason, "calibration is for model 'adxc1500', this part is 'adxc1501'");
	EXPECT_EQ(check_part_identity({"lis3dh", ""}, {"mma8452", ""}).verdict, identity_verdict::refused);
	// An unknown model on either side leaves the decision to the serial.
	EXPECT_EQ(check_part_identity({"", "A"}, part_a).verdict, identity_verdict::match);
	EXPECT_EQ(check_part_identity(part_a, {"", "A"}).verdict, identity_verdict::match);
	EXPECT_EQ(check_part_identity({"", "A"}, {"", "B"}).verdict, identity_verdict::refused);
}

TEST(PartIdentity, HostileTextIsQuotedInTheReason)
{
	const auto c = check_part_identity({"adxc1501", "A\n\x1b[2J"}, part_b);
	EXPECT_EQ(c.reason, "calibration is for serial 'A\\n\\x1b[2J', this part is 'B'");
}

TEST(PartIdentity, OfACalibrationAndDescribed)
{
	calibration cal;
	EXPECT_EQ(identity_of(cal), unidentified) << "a default calibration is of an unidentified part";
	cal.model = "adxc1501";
	cal.serial = "4711";
	EXPECT_EQ(identity_of(cal), (part_identity{"adxc1501", "4711"}));
	EXPECT_TRUE(identity_of(cal).identified());
	EXPECT_FALSE(unidentified_adxc1501.identified());
	EXPECT_EQ(describe(identity_of(cal)), "adxc1501 serial '4711'");
	EXPECT_EQ(describe(unidentified_adxc1501), "adxc1501 (no serial)");
	EXPECT_EQ(describe({"", "9"}), "a part of unknown model, serial '9'");
	EXPECT_EQ(describe(unidentified), "an unidentified part");
}

namespace {

// A capture of the simulated part (seed 42) with only the documented header: no
// '# model=', '# serial=' or any other metadata line, as a user's own rig logs it.
fs::path headerless_capture(const temp_dir &d, const std::string &name, dummy_config cfg,
			    std::size_t samples)
{
	cfg.seed = 42;
	cfg.duration = std::chrono::milliseconds(static_cast<long>(samples));
	dummy_backend dev(cfg);
	const fs::path path = d.path() / name;
	capture_writer w(path, capture_metadata{});
	while (dev.read([&](const sample &s) { w.write(s); }, 500) == read_status::ok) {
	}
	w.close();
	return path;
}

} // namespace

// Headerless captures → calibrate → store → replay of a headerless capture: the
// same unidentified part on both sides, so the calibration is used (unverifiable,
// with its warning), where it used to be refused as "model '', expected 'unknown'".
TEST(PartIdentity, HeaderlessCapturesCalibrateAndReplay)
{
	temp_dir d;
	std::vector<capture_result> caps;
	for (const char *where : {"+x", "-x", "+y", "-y", "+z", "-z"}) {
		const position p = parse_position(where);
		dummy_config cfg;
		cfg.gravity = p.expected();
		capture_reader reader(headerless_capture(d, std::string("cap") + where + ".csv", cfg, 1000));
		EXPECT_EQ(reader.metadata().model, "");
		EXPECT_EQ(reader.metadata().serial, "");
		orientation_capture cap(p, 1000);
		for (sample s; reader.next(s) && !cap.finished();)
			cap.push(s);
		caps.push_back(cap.result());
		// The writer of the calibration takes the part from the captures, as
		// tiltctl calibrate does: nothing known, nothing invented.
	}
	calibrate_options opt;
	opt.method = calibration_method::flip;
	const calibration cal = calibrate(caps, opt);
	EXPECT_EQ(identity_of(cal), part_identity{});
	const fs::path cal_path = d.path() / "cal.json";
	save_calibration(cal_path, cal);

	dummy_config at;
	at.start = {degrees(5.0), degrees(-3.0)};
	replay_backend replay(headerless_capture(d, "m.csv", at, 2000));
	const part_identity part = identity_of(replay.info());
	EXPECT_EQ(part, part_identity{});
	const calibration loaded = load_calibration(cal_path, part);
	EXPECT_EQ(loaded.steps, step_flip);
	EXPECT_EQ(check_part_identity(identity_of(loaded), part).verdict, identity_verdict::unverifiable);

	// And it is applied: the flip removes the simulated part's gain and offset
	// errors (Table 1: up to 30 mg, 15 mg → several degrees raw); what is left is
	// its nonlinearity and cross-axis (≤ 10 mg + ~1 % ⇒ well under 1°).
	pipeline_config pc;
	pc.average_n = 1000;
	pipeline p(pc, loaded);
	while (replay.read([&](const sample &s) { p.push(s); }, 500) == read_status::ok) {
	}
	const reading r = p.current_reading();
	EXPECT_EQ(r.averaged, 1000u);
	EXPECT_LT(std::hypot(r.pitch.value() - 5.0, r.roll.value() + 3.0), 1.0)
		<< "pitch " << r.pitch.value() << " roll " << r.roll.value();

	// The same calibration on an identified part (the simulated one, serial
	// sim-...) is refused: nothing shows it was made on that part.
	dummy_backend identified([] {
		dummy_config c;
		c.seed = 42;
		return c;
	}());
	EXPECT_THROW((void)load_calibration(cal_path, identity_of(identified.info())), store_error);
}
