// SPDX-License-Identifier: MIT
// The calibration chain against the simulated part of dummy_backend.hpp (written
// independently of the fits): capture six orientations, calibrate, then measure
// a slope through the pipeline.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tilt/calibrate.hpp"
#include "tilt/capture.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/pipeline.hpp"

using namespace tilt;

namespace {

dummy_config base(std::uint64_t seed)
{
	dummy_config c;
	c.seed = seed;
	c.duration = std::chrono::seconds(20);
	return c;
}

capture_result capture_at(const std::string &where, std::uint64_t seed)
{
	auto cfg = base(seed);
	const position p = parse_position(where);
	cfg.gravity = p.expected();
	dummy_backend dev(cfg);
	orientation_capture cap(p, 2000);
	while (!cap.finished())
		if (dev.read([&](const sample &s) { cap.push(s); }, 256) != read_status::ok)
			break;
	return cap.result();
}

reading measure(const calibration &cal, orientation at, std::uint64_t seed)
{
	auto cfg = base(seed);
	cfg.start = at;
	dummy_backend dev(cfg);
	pipeline_config pc;
	pc.average_n = 1000;
	pipeline p(pc, cal);
	std::size_t n = 0;
	while (n < 3000)
		dev.read([&](const sample &s) { p.push(s); ++n; }, 500);
	return p.current_reading();
}

} // namespace

TEST(EndToEndDummy, SixPositionCalibrationOfTheSimulatedPart)
{
	std::vector<capture_result> caps;
	for (const char *w : {"+x", "-x", "+y", "-y", "level", "-z"})
		caps.push_back(capture_at(w, 42));
	const auto cal = calibrate(caps, {});
	ASSERT_EQ(cal.steps, step_six_position);

	const orientation slope{degrees(5.0), degrees(-3.0)};
	const auto raw = measure(calibration{}, slope, 42);
	const auto fixed = measure(cal, slope, 42);
	const double raw_err = std::hypot(raw.pitch.value() - 5.0, raw.roll.value() + 3.0);
	const double err = std::hypot(fixed.pitch.value() - 5.0, fixed.roll.value() + 3.0);
	EXPECT_TRUE(fixed.stationary);
	EXPECT_EQ(fixed.averaged, 1000u);
	// The part's 3 % gain and 15 mg offsets are gone; what is left is its
	// nonlinearity (≤ 10 mg ⇒ ≤ 0.6°) and the noise of the captures.
	EXPECT_LT(err, 0.6) << "pitch " << fixed.pitch.value() << " roll " << fixed.roll.value();
	EXPECT_LT(err, raw_err);
	// The live estimate covers the error it claims to bound.
	EXPECT_GT(fixed.accuracy.value(), std::fabs(fixed.pitch.value() - 5.0));
	EXPECT_GT(fixed.accuracy.value(), std::fabs(fixed.roll.value() + 3.0));
	EXPECT_LT(fixed.accuracy.value(), raw.accuracy.value());
}
