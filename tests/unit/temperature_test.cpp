// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <vector>

#include "tilt/error.hpp"
#include "tilt/temperature.hpp"

using namespace tilt;

TEST(Temperature, ThreePointsFollowTheArticleSteps)
{
	// Offset(T) = 2e-6·dT² − 1.5e-4·dT + 0.015 with dT = T − 25.
	const quadratic truth{2e-6, -1.5e-4, 0.015};
	const std::vector<temperature_point> pts{
		{celsius(-40), truth(-65)}, {celsius(25), truth(0)}, {celsius(85), truth(60)}};
	const auto f = fit_temperature(pts, celsius(25));
	// Hand computed: ΔN0 = 0.015; hot 85 °C: truth(60) = 0.0072 − 0.009 + 0.015
	// = 0.0132, ΔN_p = −0.0018, slope −3e-5/°C; cold −40 °C: truth(−65) =
	// 0.00845 + 0.00975 + 0.015 = 0.0332, line there 0.015 + 0.00195 = 0.01695,
	// ΔN2 = 0.01625.
	EXPECT_NEAR(f.dn0, 0.015, 1e-15);
	EXPECT_NEAR(f.dn_p, -0.0018, 1e-15);
	EXPECT_NEAR(f.slope, -3e-5, 1e-17);
	EXPECT_NEAR(f.dn2, 0.01625, 1e-15);
	EXPECT_EQ(f.ambient, celsius(25));
	EXPECT_EQ(f.hot, celsius(85));
	EXPECT_EQ(f.cold, celsius(-40));
	EXPECT_NEAR(f.poly.a, 2e-6, 1e-15);
	EXPECT_NEAR(f.poly.b, -1.5e-4, 1e-14);
	EXPECT_NEAR(f.poly.c, 0.015, 1e-14);
	EXPECT_EQ(f.points, 3u);
}

TEST(Temperature, ReferenceAwayFromTheAmbientPoint)
{
	const quadratic truth{-3e-6, 2e-4, -0.01}; // of T − 20
	std::vector<temperature_point> pts;
	for (double t : {-30.0, 23.0, 70.0})
		pts.push_back({celsius(t), truth(t - 20.0)});
	const auto f = fit_temperature(pts, celsius(20));
	EXPECT_NEAR(f.poly.a, truth.a, 1e-14);
	EXPECT_NEAR(f.poly.b, truth.b, 1e-13);
	EXPECT_NEAR(f.poly.c, truth.c, 1e-13);
	EXPECT_EQ(f.ambient, celsius(23));
}

TEST(Temperature, TwoPointsGiveALine)
{
	const std::vector<temperature_point> pts{{celsius(25), 1.02}, {celsius(85), 1.026}};
	const auto f = fit_temperature(pts, celsius(25));
	EXPECT_EQ(f.poly.a, 0.0);
	EXPECT_NEAR(f.poly.b, 1e-4, 1e-15);
	EXPECT_NEAR(f.poly.c, 1.02, 1e-15);
	EXPECT_EQ(f.dn2, 0.0);
	EXPECT_NEAR(f.dn_p, 0.006, 1e-15);
}

TEST(Temperature, MorePointsAreFittedByLeastSquares)
{
	const quadratic truth{1e-6, 5e-5, 0.02};
	std::vector<temperature_point> pts;
	const double wiggle[] = {1e-5, -1e-5, 1e-5, -1e-5, 1e-5};
	int k = 0;
	for (double t : {-40.0, -5.0, 25.0, 60.0, 105.0})
		pts.push_back({celsius(t), truth(t - 25.0) + wiggle[k++]});
	const auto f = fit_temperature(pts, celsius(25));
	EXPECT_NEAR(f.poly.a, truth.a, 3e-9);
	EXPECT_NEAR(f.poly.b, truth.b, 3e-7);
	EXPECT_NEAR(f.poly.c, truth.c, 2e-5);
	for (double t = -40; t <= 105; t += 5)
		EXPECT_NEAR(f.poly(t - 25.0), truth(t - 25.0), 2e-5) << t;
}

TEST(Temperature, OnePointIsAConstantAndBadInputIsRefused)
{
	const std::vector<temperature_point> one{{celsius(24), 0.01}};
	const auto f = fit_temperature(one, celsius(24));
	EXPECT_EQ(f.poly, (quadratic{0.0, 0.0, 0.01}));
	EXPECT_THROW((void)fit_temperature(std::vector<temperature_point>{}, celsius(25)),
		     calibration_error);
	const std::vector<temperature_point> close{{celsius(25), 0.01}, {celsius(25.5), 0.02}};
	EXPECT_THROW((void)fit_temperature(close, celsius(25)), calibration_error);
}
