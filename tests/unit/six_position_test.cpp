// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <vector>

#include "synthetic_part.hpp"
#include "tilt/error.hpp"
#include "tilt/six_position.hpp"

using namespace tilt;

namespace {

const position six[] = {{position::kind::x_up},   {position::kind::x_down},
			{position::kind::y_up},   {position::kind::y_down},
			{position::kind::z_up},   {position::kind::z_down}};

std::vector<orientation_mean> observe(test::synthetic_part &part)
{
	std::vector<orientation_mean> obs;
	for (const auto &p : six) {
		const auto c = part.capture(p, celsius(25.0));
		obs.push_back({c.mean, p.expected()});
	}
	return obs;
}

} // namespace

TEST(SixPosition, RecoversOffsetGainAndCrossAxisExactly)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, false, false);
	const auto fit = fit_six_position(observe(part));
	for (std::size_t i = 0; i < 3; ++i) {
		EXPECT_NEAR(fit.offset[i].value(), part.truth.axis[i].offset.c, 1e-12) << i;
		EXPECT_NEAR(fit.gain[i], part.truth.axis[i].gain.c, 1e-12) << i;
		for (std::size_t j = 0; j < 3; ++j)
			EXPECT_NEAR(fit.cross_axis[i][j], part.truth.cross_axis[i][j], 1e-12);
	}
	EXPECT_LT(fit.residual_rms.value(), 1e-9);
	EXPECT_LT(fit.condition, 10.0);
}

TEST(SixPosition, ApplyReproducesWExactly)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, false, false);
	part.noise_rms = 0.004;
	const auto fit = fit_six_position(observe(part));
	calibration cal;
	store_six_position(fit, cal);
	const std::array<std::array<double, 3>, 4> raws{
		{{0.3, -0.2, 0.9}, {-1.1, 0.05, 0.0}, {0.0, 0.0, 0.0}, {0.7, 0.7, -0.2}}};
	for (const auto &r : raws) {
		const auto a = cal.apply({g_force(r[0]), g_force(r[1]), g_force(r[2])}, celsius(25));
		for (std::size_t i = 0; i < 3; ++i) {
			const double w = fit.w[i][0] * r[0] + fit.w[i][1] * r[1] + fit.w[i][2] * r[2] +
					 fit.w[i][3];
			EXPECT_NEAR(a[i].value(), w, 1e-12);
		}
	}
}

TEST(SixPosition, NoisyCapturesRecoverThePartWithinTheNoise)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, false, false);
	part.noise_rms = 0.004; // per sample; 1000-sample means: 0.13 mg
	auto obs = observe(part);
	// Extra orientations make it overdetermined beyond six.
	for (double deg : {20.0, -35.0}) {
		const position p{position::kind::angle, degrees(deg)};
		obs.push_back({part.capture(p, celsius(25.0)).mean, p.expected()});
	}
	const auto fit = fit_six_position(obs);
	calibration cal;
	store_six_position(fit, cal);
	for (double deg = -80; deg <= 80; deg += 20) {
		const position p{position::kind::angle, degrees(deg)};
		const auto a = cal.apply(part.raw(p.expected(), celsius(25.0)), celsius(25.0));
		for (std::size_t i = 0; i < 3; ++i)
			EXPECT_NEAR(a[i].value(), p.expected()[i].value(), 0.6e-3) << deg;
	}
	EXPECT_GT(fit.residual_rms.value(), 0.0);
	EXPECT_LT(fit.residual_rms.value(), 0.5);
}

TEST(SixPosition, InsufficientOrDegenerateInputIsRefused)
{
	test::synthetic_part part;
	part.truth = test::awkward_truth(true, false, false);
	auto obs = observe(part);
	const std::vector<orientation_mean> three(obs.begin(), obs.begin() + 3);
	EXPECT_THROW((void)fit_six_position(three), calibration_error);
	// Six captures, all in the same orientation.
	const std::vector<orientation_mean> same(6, obs[0]);
	EXPECT_THROW((void)fit_six_position(same), calibration_error);
	// ±x and ±y only: z is never excited.
	const std::vector<orientation_mean> flat(obs.begin(), obs.begin() + 4);
	EXPECT_THROW((void)fit_six_position(flat), calibration_error);
}
