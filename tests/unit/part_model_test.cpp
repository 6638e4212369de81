// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tilt/part_model.hpp"

using namespace tilt;
using namespace std::chrono_literals;

namespace {

constexpr double mg = 1e-3;

std::array<g_force, 3> vec(double x, double y, double z)
{
	return {g_force(x), g_force(y), g_force(z)};
}

error_model noiseless()
{
	error_model m;
	m.noise_rms = milli_g(0.0);
	m.gyro_noise_rms = deg_per_s(0.0);
	m.temperature_noise_rms = celsius(0.0);
	m.quantize = false;
	return m;
}

// The largest |f(T)| over the specified temperature range, on a 0.1 °C grid.
template <class F>
double max_over_temperature(F f)
{
	double m = 0.0;
	for (double t = -40.0; t <= 105.0 + 1e-9; t += 0.1)
		m = std::max(m, std::abs(f(celsius(t))));
	return m;
}

} // namespace

TEST(NoiseGenerator, UniformIsTheStandardMersenneTwister)
{
	// The standard fixes the 10000th output of a default-seeded mt19937_64; the
	// uniforms are its top 53 bits, so they are the same on every library.
	noise_generator g(5489u);
	double u = 0.0;
	for (int k = 0; k < 10000; ++k)
		u = g.uniform();
	EXPECT_EQ(u, static_cast<double>(9981545732273789042ull >> 11) * 0x1.0p-53);
}

TEST(NoiseGenerator, GaussianHasUnitVarianceAndBoundedStaysInside)
{
	noise_generator g(7);
	double sum = 0.0, sq = 0.0;
	const int n = 200000;
	for (int k = 0; k < n; ++k) {
		const double x = g.gaussian();
		sum += x;
		sq += x * x;
	}
	EXPECT_NEAR(sum / n, 0.0, 0.01);
	EXPECT_NEAR(sq / n, 1.0, 0.01);

	double worst = 0.0, bsq = 0.0;
	for (int k = 0; k < n; ++k) {
		const double x = g.bounded(3.0);
		worst = std::max(worst, std::abs(x));
		bsq += x * x;
	}
	EXPECT_LE(worst, 3.0);
	EXPECT_GT(worst, 2.5); // the tails are reached, not clipped early
	// σ = limit/3, a little less after truncating the 0.27 % beyond 3σ.
	EXPECT_NEAR(std::sqrt(bsq / n), 0.9866, 0.01);
}

TEST(PartModel, DrawIsDeterministicFromTheSeed)
{
	const error_model m;
	const part a = draw_part(m, 42), b = draw_part(m, 42), c = draw_part(m, 43);
	for (std::size_t i = 0; i < 3; ++i) {
		EXPECT_EQ(a.axis[i].gain, b.axis[i].gain);
		EXPECT_EQ(a.axis[i].offset, b.axis[i].offset);
		EXPECT_EQ(a.axis[i].temperature, b.axis[i].temperature);
		EXPECT_EQ(a.axis[i].drift_phase, b.axis[i].drift_phase);
		EXPECT_NE(a.axis[i].gain, c.axis[i].gain);
	}
	EXPECT_EQ(a.serial, b.serial);
	EXPECT_NE(a.serial, c.serial);
	EXPECT_EQ(a.model, "adxc1501");

	noise_generator ga(1), gb(1);
	for (int k = 0; k < 100; ++k) {
		const auto t = std::chrono::milliseconds(k);
		const sample sa = a.measure(vec(0.1, 0.2, 0.97), celsius(40), t, ga);
		const sample sb = b.measure(vec(0.1, 0.2, 0.97), celsius(40), t, gb);
		EXPECT_EQ(sa.accel, sb.accel);
		EXPECT_EQ(sa.yaw_rate, sb.yaw_rate);
		EXPECT_EQ(sa.temperature, sb.temperature);
	}
}

TEST(PartModel, TwoAxisPartSharesXAndYWithItsThreeAxisTwin)
{
	const error_model m;
	const part p2 = draw_part(m, 9, 2), p3 = draw_part(m, 9, 3);
	EXPECT_EQ(p2.model, "adxc1500");
	EXPECT_EQ(p2.accel_axes, 2u);
	EXPECT_EQ(p2.axis[0].gain, p3.axis[0].gain);
	EXPECT_EQ(p2.axis[1].offset, p3.axis[1].offset);
	noise_generator g(3);
	const sample s = p2.measure(vec(0, 0, 1), celsius(25), 0ns, g);
	EXPECT_EQ(s.accel_axes, 2u);
	EXPECT_EQ(s.accel[2].value(), 0.0);
}

// Every drawn term stays within Table 1, and the shapes have the stated extremes.
TEST(PartModel, PopulationStaysWithinTableOne)
{
	const error_model m;
	double gain_sq = 0.0;
	int n = 0;
	double worst_variation = 0.0;
	for (std::uint64_t seed = 1; seed <= 300; ++seed) {
		const part p = draw_part(m, seed);
		for (std::size_t i = 0; i < 3; ++i) {
			const auto &ax = p.axis[i];
			EXPECT_LE(std::abs(ax.gain - 1.0), 0.03);
			EXPECT_LE(std::abs(ax.offset), 15 * mg);
			EXPECT_LE(ax.variation, 50 * mg);
			worst_variation = std::max(worst_variation, ax.variation);
			gain_sq += (ax.gain - 1.0) * (ax.gain - 1.0);
			++n;

			// The parabola reaches 80 % of the variation over -40…105 °C, 0 at 25 °C.
			const double para = max_over_temperature(
				[&](celsius t) { return p.temperature_offset_of(i, t).value(); });
			EXPECT_NEAR(para, 0.8 * ax.variation, 1e-3 * ax.variation + 1e-12);
			EXPECT_EQ(p.temperature_offset_of(i, celsius(25)).value(), 0.0);

			// The rest stays within 20 %, over temperature and ageing, and is 0 at
			// 25 °C when new.
			for (auto age : {0h, 24h * 30, 24h * 365, 24h * 3650}) {
				const double d = max_over_temperature(
					[&](celsius t) { return p.drift(i, t, age).value(); });
				EXPECT_LE(d, 0.2 * ax.variation + 1e-15);
			}
			EXPECT_NEAR(p.drift(i, celsius(25), 0ns).value(), 0.0, 1e-15);

			// Nonlinearity: 0 on the ±1 g line, largest deviation over ±500 mg as drawn.
			const double nl = std::abs(ax.nl_even) + std::abs(ax.nl_odd);
			EXPECT_LE(nl, 10 * mg);
			double worst = 0.0;
			for (double u = -0.5; u <= 0.5 + 1e-12; u += 0.001)
				worst = std::max(worst, std::abs(p.nonlinearity(i, g_force(u)).value()));
			EXPECT_NEAR(worst, nl, 1e-12);
			EXPECT_NEAR(p.nonlinearity(i, g_force(1.0)).value(), 0.0, 1e-15);
			EXPECT_NEAR(p.nonlinearity(i, g_force(-1.0)).value(), 0.0, 1e-15);
			// Held beyond ±1.2 g: never more than the datasheet's ~30 mg over ±2 g.
			EXPECT_LE(std::abs(p.nonlinearity(i, g_force(2.0)).value()), 3.5 * nl);
		}
	}
	// 3σ = limit: σ of the gain error ≈ 1 %.
	EXPECT_NEAR(std::sqrt(gain_sq / n), 0.01, 0.001);
	EXPECT_GT(worst_variation, 35 * mg); // the population does reach the bound region
}

// Before calibration every part is within the article's 129 mg (here without the
// noise: 30 + 15 + 10 + 50 mg, plus the 0.1 % cross-axis coupling); after an ideal
// flip at 25 °C and a three-point compensation of the parabola, only the
// nonlinearity and the 20 % drift remain: 10 + 10 mg.
TEST(PartModel, ErrorBudgetOfTheArticleHolds)
{
	const error_model m = noiseless();
	for (std::uint64_t seed = 1; seed <= 200; ++seed) {
		const part p = draw_part(m, seed);
		for (double t = -40.0; t <= 105.0; t += 14.5) {
			for (double deg = -30.0; deg <= 30.0; deg += 5.0) {
				const double r = deg * std::numbers::pi / 180.0;
				const auto a = vec(std::sin(r), 0.0, std::cos(r));
				const double raw = p.expected(0, a, celsius(t), 0ns).value();
				EXPECT_LE(std::abs(raw - a[0].value()), (30 * 0.5 + 15 + 10 + 50 + 2) * mg);

				const double corrected = (raw - p.axis[0].offset -
							  p.temperature_offset_of(0, celsius(t)).value()) /
							 p.axis[0].gain;
				EXPECT_LE(std::abs(corrected - a[0].value()), (10 + 10 + 2) * mg)
					<< "seed " << seed << " at " << t << " °C, " << deg << "°";
			}
		}
	}
}

// The article's two-point flip (with the corrected gain formula) recovers the
// drawn offset and gain exactly: the nonlinearity vanishes at ±1 g.
TEST(PartModel, FlipRecoversOffsetAndGain)
{
	const error_model m = noiseless();
	noise_generator g(1);
	for (std::uint64_t seed = 1; seed <= 50; ++seed) {
		const part p = draw_part(m, seed);
		const double up = p.measure(vec(1, 0, 0), celsius(25), 0ns, g).accel[0].value();
		const double down = p.measure(vec(-1, 0, 0), celsius(25), 0ns, g).accel[0].value();
		EXPECT_NEAR((up + down) / 2.0, p.axis[0].offset, 1e-15);
		EXPECT_NEAR((up - down) / 2.0, p.axis[0].gain, 1e-15);
	}
}

TEST(PartModel, NoiseIsWhiteWithTheTableRms)
{
	const part p = draw_part(error_model{}, 5);
	noise_generator g(11);
	const auto a = vec(0.3, -0.1, 0.95);
	const double truth = p.expected(0, a, celsius(25), 0ns).value();
	const int n = 100000;
	double sum = 0.0, sq = 0.0, lag = 0.0, prev = 0.0;
	for (int k = 0; k < n; ++k) {
		const double e = p.measure(a, celsius(25), 0ns, g).accel[0].value() - truth;
		sum += e;
		sq += e * e;
		lag += e * prev;
		prev = e;
	}
	EXPECT_NEAR(sum / n, 0.0, 0.05 * mg);
	EXPECT_NEAR(std::sqrt(sq / n), 4.0 * mg, 0.05 * mg);
	EXPECT_NEAR(lag / sq, 0.0, 0.02); // uncorrelated from sample to sample

	part fast = p;
	fast.set_sample_rate(4000.0);
	double fsq = 0.0;
	for (int k = 0; k < n; ++k) {
		const double e = fast.measure(a, celsius(25), 0ns, g).accel[0].value() - truth;
		fsq += e * e;
	}
	EXPECT_NEAR(std::sqrt(fsq / n), 8.0 * mg, 0.1 * mg); // √(4000/1000) × 4 mg
}

TEST(PartModel, ReadingsAreQuantisedAndClippedLikeTheRegisters)
{
	const part p = draw_part(error_model{}, 2);
	noise_generator g(2);
	const sample s = p.measure(vec(0.25, 3.0, -3.0), celsius(60.123), 0ns, g, deg_per_s(1000));
	EXPECT_EQ(s.accel[0].value() * 16384.0, std::round(s.accel[0].value() * 16384.0));
	EXPECT_EQ(s.accel[1].value(), 32767.0 / 16384.0);
	EXPECT_EQ(s.accel[2].value(), -2.0);
	EXPECT_EQ(s.yaw_rate.value(), 300.0);
	const double lsb = (s.temperature.value() - 25.0) / 0.004;
	EXPECT_NEAR(lsb, std::round(lsb), 1e-6);
}

TEST(PartModel, IdealPartReadsTheTruth)
{
	const part p = draw_part(error_model::ideal(), 77);
	noise_generator g(1);
	const sample s = p.measure(vec(0.5, -0.25, 0.8), celsius(90), 5h, g, deg_per_s(12.5));
	EXPECT_DOUBLE_EQ(s.accel[0].value(), 0.5);
	EXPECT_DOUBLE_EQ(s.accel[1].value(), -0.25);
	EXPECT_DOUBLE_EQ(s.accel[2].value(), 0.8);
	EXPECT_DOUBLE_EQ(s.yaw_rate.value(), 12.5);
	EXPECT_DOUBLE_EQ(s.temperature.value(), 90.0);
	EXPECT_EQ(s.time, std::chrono::nanoseconds(5h));
}

// The arithmetic worst case of Table 1 as a part: each term at its limit with the
// requested sign, where the article puts it.
TEST(PartModel, CornerPartHasEveryTableOneTermAtItsLimit)
{
	const error_model m = noiseless();
	const auto p = make_corner_part(m, {1, 1, -1}, 3);
	EXPECT_EQ(p.model, "adxc1501");
	EXPECT_EQ(p.serial, "sim-corner++-");
	const auto aged = std::chrono::duration_cast<std::chrono::nanoseconds>(m.ageing_time);
	for (std::size_t i = 0; i < 3; ++i) {
		const double s = i == 2 ? -1.0 : 1.0;
		// Sensitivity and offset, seen by a flip of the new part at 25 °C.
		auto e = vec(0, 0, 0);
		e[i] = g_force(1.0);
		const double up = p.expected(i, e, celsius(25), 0s).value();
		e[i] = g_force(-1.0);
		const double down = p.expected(i, e, celsius(25), 0s).value();
		EXPECT_NEAR((up - down) / 2.0, 1.0 + s * 0.03, 1e-12);
		EXPECT_NEAR((up + down) / 2.0, s * 15 * mg, 1e-12);
		// The calibratable parabola: 40 mg at 105 °C, its extreme, 0 at 25 °C.
		EXPECT_NEAR(p.temperature_offset_of(i, celsius(105)).value(), s * 40 * mg, 1e-12);
		EXPECT_NEAR(p.temperature_offset_of(i, celsius(-40)).value(), s * 40 * mg * 65 * 65 / 6400,
			    1e-12);
		EXPECT_NEAR(max_over_temperature([&](celsius t) { return p.temperature_offset_of(i, t).value(); }),
			    40 * mg, 1e-12);
		// The uncalibratable 20 %: nothing when new, 10 mg at the end of the
		// ageing time whatever the temperature.
		for (double t : {-40.0, 25.0, 85.0, 105.0}) {
			EXPECT_NEAR(p.drift(i, celsius(t), 0s).value(), 0.0, 1e-15);
			EXPECT_NEAR(p.drift(i, celsius(t), aged).value(), s * 10 * mg, 1e-12);
		}
		EXPECT_NEAR(p.offset(i, celsius(105), aged).value(), s * 65 * mg, 1e-12);
		// Nonlinearity: 10 mg at ±0.5 g (±30°) of the same sign, 0 at 0 and ±1 g.
		for (double u : {-0.5, 0.5})
			EXPECT_NEAR(p.nonlinearity(i, g_force(u)).value(), s * 10 * mg, 1e-12);
		for (double u : {-1.0, 0.0, 1.0})
			EXPECT_NEAR(p.nonlinearity(i, g_force(u)).value(), 0.0, 1e-15);
		for (std::size_t j = 0; j < 3; ++j)
			EXPECT_EQ(p.cross_axis[i][j], i == j ? 1.0 : 0.0);
	}
	// Noise-free: the caller adds the noise peak (it depends on the averaging).
	noise_generator rng(1);
	const auto a = p.measure(vec(0.5, 0, 0.866), celsius(105), aged, rng);
	const auto b = p.measure(vec(0.5, 0, 0.866), celsius(105), aged, rng);
	EXPECT_EQ(a.accel, b.accel);
	EXPECT_NEAR(a.accel[0].value(), 0.5 * 1.03 + (15 + 40 + 10 + 10) * mg, 1e-12);

	const auto flat = make_corner_part(m, {-1, 0, 0}, 2);
	EXPECT_EQ(flat.model, "adxc1500");
	EXPECT_EQ(flat.accel_axes, 2u);
	EXPECT_NEAR(flat.offset(0, celsius(105), aged).value(), -65 * mg, 1e-12);
	EXPECT_EQ(flat.offset(1, celsius(105), aged).value(), 0.0);
	EXPECT_EQ(flat.axis[1].gain, 1.0);
}
