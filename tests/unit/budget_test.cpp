// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>

#include "tilt/budget.hpp"

using namespace tilt;

TEST(Budget, Table1BeforeCalibration)
{
	const auto r = compute_budget(table1_before());
	EXPECT_NEAR(r.sensitivity_error.value(), 30.0, 1e-12);
	EXPECT_NEAR(r.initial_offset.value(), 15.0, 1e-12);
	EXPECT_NEAR(r.nonlinearity.value(), 10.0, 1e-12);
	EXPECT_NEAR(r.offset_variation.value(), 50.0, 1e-12);
	EXPECT_NEAR(r.noise.value(), 24.0, 1e-12);
	EXPECT_NEAR(r.total.value(), 129.0, 1e-12);
	EXPECT_NEAR(r.worst_case.value(), 7.4, 0.05);
	EXPECT_NEAR(r.worst_case.value(), std::asin(0.129) * 180 / std::numbers::pi, 1e-12);
}

TEST(Budget, Table1AfterCalibration)
{
	const auto r = compute_budget(table1_after());
	EXPECT_EQ(r.sensitivity_error.value(), 0.0);
	EXPECT_EQ(r.initial_offset.value(), 0.0);
	EXPECT_NEAR(r.noise.value(), 2.4, 1e-12);
	EXPECT_NEAR(r.total.value(), 22.4, 1e-12);
	EXPECT_NEAR(r.worst_case.value(), 1.28, 0.005);
}

TEST(Budget, HandComputedAndSaturated)
{
	budget_inputs in;
	in.nonlinearity = milli_g(5);
	in.noise_rms = milli_g(2);
	in.averaging = 16;
	in.k_sigma = 3;
	const auto r = compute_budget(in); // 5 + 3·2/4 = 6.5 mg
	EXPECT_NEAR(r.noise.value(), 1.5, 1e-12);
	EXPECT_NEAR(r.total.value(), 6.5, 1e-12);
	EXPECT_NEAR(r.worst_case.value(), std::asin(0.0065) * 180 / std::numbers::pi, 1e-12);
	in.offset_variation = milli_g(2000);
	EXPECT_EQ(compute_budget(in).worst_case.value(), 90.0);
}

TEST(Budget, InverseNormalCdfAgainstKnownValues)
{
	EXPECT_NEAR(inverse_normal_cdf(0.5), 0.0, 1e-15);
	EXPECT_NEAR(inverse_normal_cdf(0.975), 1.959963984540054, 1e-13);
	EXPECT_NEAR(inverse_normal_cdf(0.841344746068543), 1.0, 1e-12);
	EXPECT_NEAR(inverse_normal_cdf(0.001), -3.090232306167814, 1e-12);
	EXPECT_NEAR(inverse_normal_cdf(1e-9), -5.997807015007687, 1e-10);
	EXPECT_NEAR(inverse_normal_cdf(1e-300), -37.0470962993612, 1e-9);
	EXPECT_NEAR(inverse_normal_cdf(1.0 - 1e-12), 7.034483825301131, 1e-4);
	EXPECT_THROW((void)inverse_normal_cdf(0.0), std::domain_error);
	EXPECT_THROW((void)inverse_normal_cdf(1.0), std::domain_error);
}

TEST(Budget, KSigmaFromTheMissionProfile)
{
	// P(|z| > 6) = 1.973e-9: r = 2e-9 asks for k ≈ 6.0.
	EXPECT_NEAR(k_sigma_for_probability(2e-9), 6.0, 0.01);
	EXPECT_NEAR(k_sigma_for_probability(std::erfc(6.0 / std::numbers::sqrt2)), 6.0, 1e-9);
	EXPECT_NEAR(k_sigma_for_probability(0.0455), 2.0, 0.001);
	EXPECT_NEAR(k_sigma_for_probability(0.05), 1.959963984540054, 1e-12);
	// E = M × r: one exceedance in 500 million runs.
	EXPECT_NEAR(k_sigma_for_mission(5e8, 1), 6.0, 0.01);
	EXPECT_GT(k_sigma_for_mission(1e12, 1), k_sigma_for_mission(1e9, 1));
	EXPECT_THROW((void)k_sigma_for_mission(10, 20), std::domain_error);
}

TEST(Budget, TableFormatter)
{
	const auto t = format_budget_table({{"Before", compute_budget(table1_before())},
					    {"After", compute_budget(table1_after())}});
	EXPECT_NE(t.find("Before"), std::string::npos);
	EXPECT_NE(t.find("129.0 mg"), std::string::npos);
	EXPECT_NE(t.find("22.4 mg"), std::string::npos);
	EXPECT_NE(t.find("7.41 deg"), std::string::npos);
	EXPECT_NE(t.find("1.28 deg"), std::string::npos);
	EXPECT_NE(t.find("Total offset variation"), std::string::npos);
}
