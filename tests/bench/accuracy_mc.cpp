// SPDX-License-Identifier: MIT
// Accuracy Monte Carlo: a population of simulated parts drawn from the article's
// error model, each calibrated through the code tiltd runs (dummy backend →
// orientation_capture → calibrate) and then measured at random angles and
// temperatures through tilt::pipeline. Prints the worst-case and 99th-percentile
// tilt error of three procedures beside the article's Table 1, then the same
// procedures on the "corner" part (every Table 1 term at its limit, signs
// aligned), which reproduces the article's arithmetic worst case by simulation,
// and a summary of every figure against its target and the article's.
//
// It also checks the live Accuracy (a 99 % bound, accuracy.hpp) against the
// errors of the simulation, which is independent of it: the part model draws each
// term as a truncated Gaussian, the bound assumes only the spec limits. For every
// procedure — the three above, the simpler ones (zero, flip without temperature
// compensation), (b), (c) measured again at the end of the ageing time, and (b),
// (c) on parts given an ageing offset uniform within ±10 mg per axis — it
// prints the share of pitch and roll errors within Accuracy (target ≥ 99 %) and
// median Accuracy / median |error| (target ≤ 2). Printed, never asserted.
//
// Usage: bench_accuracy_mc [--parts N] [--seed S] [--measurements K]
//                          [--capture-samples N] [--axes 2|3]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "tilt/calibrate.hpp"
#include "tilt/capture.hpp"
#include "tilt/coverage_bound.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/inclination.hpp"
#include "tilt/part_model.hpp"
#include "tilt/pipeline.hpp"

namespace {

using namespace std::chrono_literals;
using tilt::position;
using kind = tilt::position::kind;

struct settings {
	std::size_t parts = 1000;
	std::uint64_t seed = 20240501;
	std::size_t measurements = 4;
	std::size_t capture_samples = 500;
	unsigned axes = 3;
};

// Independent noise for every capture and measurement of one part, as a real part
// gives: the part comes from its seed, each run's noise from a seed of its own.
class noise_seeds {
public:
	explicit noise_seeds(std::uint64_t part_seed) : base_(part_seed * 0x9e3779b97f4a7c15ull) {}
	std::uint64_t next() { return base_ ^ (0xd1b54a32d192ed03ull * ++count_); }

private:
	std::uint64_t base_;
	std::uint64_t count_ = 0;
};

// Where a part comes from: drawn from the population by seed, or a given one (the
// corner), possibly aged.
struct part_source {
	std::uint64_t seed = 0;
	const tilt::part *given = nullptr;
	unsigned axes = 3;
	std::chrono::nanoseconds age{};
};

tilt::dummy_config base_config(const part_source &src, double temperature, std::uint64_t noise)
{
	tilt::dummy_config cfg;
	cfg.accel_axes = src.axes;
	cfg.seed = src.seed;
	if (src.given)
		cfg.custom_part = *src.given;
	cfg.noise_seed = noise;
	cfg.age = src.age;
	cfg.temperature = tilt::celsius(temperature);
	return cfg;
}

tilt::capture_result capture(const settings &s, const part_source &src, noise_seeds &noise,
			     position where, double temperature)
{
	auto cfg = base_config(src, temperature, noise.next());
	cfg.gravity = where.expected();
	tilt::dummy_backend sim(cfg);
	tilt::orientation_capture cap(where, s.capture_samples);
	const tilt::sample_sink sink = [&cap](const tilt::sample &x) { cap.push(x); };
	while (!cap.finished())
		sim.read(sink, 64);
	return cap.result(); // throws if the capture failed: the benchmark is then wrong
}

std::vector<position> flips(unsigned axes)
{
	std::vector<position> p{{kind::x_up, {}}, {kind::x_down, {}}, {kind::y_up, {}},
				{kind::y_down, {}}};
	if (axes == 3) {
		p.push_back({kind::z_up, {}});
		p.push_back({kind::z_down, {}});
	} else {
		p.push_back({kind::level, {}});
	}
	return p;
}

constexpr double ambient = 25.0, hot = 85.0, cold = -40.0;

tilt::calibrate_options options_for(unsigned axes, tilt::calibration_method m)
{
	tilt::calibrate_options o;
	o.method = m;
	o.model = axes == 3 ? "adxc1501" : "adxc1500";
	o.accel_axes = axes;
	o.created = "2024-05-01T00:00:00Z";
	return o;
}

// The article: ±1 g flip at ambient for offset and gain, and the offset at hot and
// cold (level) for the three-point temperature compensation of the offset.
tilt::calibration article_calibration(const settings &s, const part_source &src, noise_seeds &noise)
{
	std::vector<tilt::capture_result> caps;
	for (const auto &p : flips(src.axes))
		caps.push_back(capture(s, src, noise, p, ambient));
	caps.push_back(capture(s, src, noise, {kind::level, {}}, hot));
	caps.push_back(capture(s, src, noise, {kind::level, {}}, cold));
	return tilt::calibrate(caps, options_for(src.axes, tilt::calibration_method::flip));
}

// Simpler procedures: a level zero at ambient; the ±1 g flip at ambient alone.
tilt::calibration zero_calibration(const settings &s, const part_source &src, noise_seeds &noise)
{
	const std::vector<tilt::capture_result> caps{capture(s, src, noise, {kind::level, {}}, ambient)};
	return tilt::calibrate(caps, options_for(src.axes, tilt::calibration_method::zero));
}

tilt::calibration flip_calibration(const settings &s, const part_source &src, noise_seeds &noise)
{
	std::vector<tilt::capture_result> caps;
	for (const auto &p : flips(src.axes))
		caps.push_back(capture(s, src, noise, p, ambient));
	return tilt::calibrate(caps, options_for(src.axes, tilt::calibration_method::flip));
}

// Beyond it: ±1 g on every axis at all three temperatures (offset and gain over
// temperature; six-position with cross-axis on a 3-axis part) and, at ambient,
// captures tilted about y (pitch: x's linearity) and about x (roll: y's), both
// giving z its own.
tilt::calibration best_calibration(const settings &s, const part_source &src, noise_seeds &noise)
{
	std::vector<tilt::capture_result> caps;
	for (double t : {ambient, hot, cold})
		for (const auto &p : flips(src.axes))
			caps.push_back(capture(s, src, noise, p, t));
	for (double a : {-30.0, -20.0, -10.0, 10.0, 20.0, 30.0}) {
		caps.push_back(capture(s, src, noise, {kind::angle, tilt::degrees(a)}, ambient));
		caps.push_back(capture(s, src, noise, {kind::roll, tilt::degrees(a)}, ambient));
	}
	return tilt::calibrate(caps, options_for(src.axes, tilt::calibration_method::automatic));
}

struct procedure {
	const char *name;
	std::size_t average_n;
	const char *article;   // the article's worst case, degrees ("-": none)
	double target = 0.0;   // degrees
	std::vector<double> pitch_err;
	std::vector<double> roll_err;
	std::size_t covered = 0; // |error| within the live accuracy estimate
	std::size_t count = 0;
	std::vector<double> accuracy;  // the live Accuracy of each reading
	std::size_t angles_covered = 0; // pitch and roll counted apart
	bool aged = false;              // measured at the end of the ageing time
};

struct outcome {
	double pitch_err = 0.0;
	double roll_err = 0.0;
	double tilt_axis_err = 0.0; // corrected mean of x minus sin(pitch), g
	double accuracy = 0.0;      // the pipeline's live estimate, degrees
};

// One reading of `average_n` samples at a pose. `peak` is added to every sample
// (per axis, g): the corner's noise at its 6σ peak, or an ageing offset.
outcome measure(const part_source &src, std::uint64_t noise, const tilt::calibration &cal,
		tilt::orientation pose, double temperature, std::size_t average_n,
		const std::array<double, 3> &peak = {})
{
	auto cfg = base_config(src, temperature, noise);
	cfg.start = pose;
	tilt::dummy_backend sim(cfg);
	tilt::pipeline_config pc;
	pc.average_n = average_n;
	tilt::pipeline p(pc, cal);
	std::size_t n = 0;
	const tilt::sample_sink sink = [&](const tilt::sample &x) {
		tilt::sample y = x;
		for (std::size_t i = 0; i < 3; ++i)
			y.accel[i] += tilt::g_force(peak[i]);
		p.push(y);
		++n;
	};
	while (n < average_n)
		sim.read(sink, average_n - n);
	const auto r = p.current_reading();
	outcome o;
	o.pitch_err = std::fabs(r.pitch.value() - pose.pitch.value());
	o.roll_err = std::fabs(r.roll.value() - pose.roll.value());
	o.tilt_axis_err = p.mean_accel()[0].value() - std::sin(tilt::to_rad(pose.pitch).value());
	o.accuracy = r.accuracy.value();
	return o;
}

// The floor of the ratio: a bound that knows each reading's error distribution
// exactly — the ageing offset's alone, uniform within ±limit per axis, on a
// part with no other error — against the error that offset alone makes at this
// pose (the same offsets as the "+ ageing offset" rows).
outcome oracle(unsigned axes, tilt::orientation pose, const std::array<double, 3> &offset, double limit)
{
	const auto g = tilt::gravity_in_sensor_frame(pose);
	const auto angles = [axes](std::array<double, 3> a) {
		std::array<tilt::g_force, 3> v{tilt::g_force(a[0]), tilt::g_force(a[1]), tilt::g_force(a[2])};
		if (axes < 3)
			v[2] = tilt::reconstruct_z(v[0], v[1]);
		const auto att = tilt::tri_axis_attitude(v);
		return std::array<double, 2>{att.pitch.value(), att.roll.value()};
	};
	std::array<double, 3> truth{}, aged{};
	for (std::size_t i = 0; i < 3; ++i) {
		truth[i] = g[i].value();
		aged[i] = truth[i] + offset[i];
	}
	const auto t = angles(truth);
	const auto e = angles(aged);
	// Each axis's offset moves each angle by ∂θ/∂a_i · o_i: a uniform term of
	// half-width |∂θ/∂a_i| · limit (central differences).
	std::array<std::vector<double>, 2> widths;
	constexpr double d = 1e-6;
	for (std::size_t i = 0; i < axes; ++i) {
		auto up = truth, down = truth;
		up[i] += d;
		down[i] -= d;
		const auto u = angles(up), w = angles(down);
		for (std::size_t k = 0; k < 2; ++k)
			widths[k].push_back(std::fabs(u[k] - w[k]) / (2.0 * d) * limit);
	}
	outcome o;
	o.pitch_err = std::fabs(e[0] - t[0]);
	o.roll_err = std::fabs(e[1] - t[1]);
	o.accuracy = std::max(tilt::coverage_bound(widths[0], 0.0, 0.99), tilt::coverage_bound(widths[1], 0.0, 0.99));
	return o;
}

void record(procedure &proc, const outcome &o)
{
	proc.pitch_err.push_back(o.pitch_err);
	proc.roll_err.push_back(o.roll_err);
	proc.covered += std::max(o.pitch_err, o.roll_err) <= o.accuracy ? 1 : 0;
	proc.angles_covered += (o.pitch_err <= o.accuracy ? 1 : 0) + (o.roll_err <= o.accuracy ? 1 : 0);
	proc.accuracy.push_back(o.accuracy);
	proc.count += 1;
}

double percentile(std::vector<double> v, double q)
{
	if (v.empty())
		return 0.0;
	std::sort(v.begin(), v.end());
	const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
	return v[std::min(i, v.size() - 1)];
}

double worst(const std::vector<double> &v)
{
	return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

double deg_of(double x)
{
	return std::asin(std::clamp(x, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// The corner: the arithmetic worst case of Table 1 made a part (make_corner_part:
// sensitivity +3 %, offset +15 mg, nonlinearity +10 mg at ±30°, offset variation
// +50 mg = the 40 mg parabola at 105 °C plus 10 mg of ageing drift) with the signs
// aligned to add up in the pitch, calibrated new and noise-free (the article's
// calibration is exact: 0 mg after it), and measured at the end of its ageing time
// with the noise at its 6σ peak of the averaged mean (6·4 mg/√n) added to every
// sample. The angle (pitch only, the article's tilt axis x, −30…30° in 5° steps)
// and the temperature (−40, 25, 85, 105 °C) of the worst error are searched, not
// assumed.
struct corner_kind {
	const char *name;
	unsigned axes;
	// Signs per axis for a positive pitch error (negated for the other corner).
	// For the tri-axis formula pitch = atan2(x, √(y² + z²)) a smaller z steepens
	// the pitch too, so z's terms take the opposite sign of x's.
	std::array<int, 3> sign;
	bool article_formula; // θ = asin(A) on one axis, as Table 1 converts
};

struct corner_result {
	double pitch_err = 0.0;
	double tilt_axis_mg = 0.0; // signed error of the tilt axis at the worst point
	double angle = 0.0;
	double temperature = 0.0;
	bool covered = false;
};

corner_result corner(const settings &s, const corner_kind &k, const procedure &proc)
{
	const tilt::error_model model;
	const double sigma = tilt::to_g(model.noise_rms).value();
	corner_result worst_case;
	for (const int flip : {1, -1}) {
		std::array<int, 3> sign{};
		for (std::size_t i = 0; i < 3; ++i)
			sign[i] = flip * k.sign[i];
		const tilt::part p = tilt::make_corner_part(model, sign, k.axes);
		part_source src{0, &p, k.axes, {}};
		noise_seeds noise(0);
		tilt::calibration cal;
		if (proc.average_n == 100)
			cal = article_calibration(s, src, noise);
		else if (proc.average_n == 1000)
			cal = best_calibration(s, src, noise);
		src.age = std::chrono::duration_cast<std::chrono::nanoseconds>(model.ageing_time);
		std::array<double, 3> peak{};
		for (std::size_t i = 0; i < k.axes; ++i)
			peak[i] = sign[i] * 6.0 * sigma / std::sqrt(static_cast<double>(proc.average_n));
		for (double t : {cold, ambient, hot, 105.0})
			for (double a = -30.0; a <= 30.0; a += 5.0) {
				const auto o = measure(src, noise.next(), cal, {tilt::degrees(a), tilt::degrees(0.0)},
						       t, proc.average_n, peak);
				if (o.pitch_err > worst_case.pitch_err)
					worst_case = {o.pitch_err, 1000.0 * o.tilt_axis_err, a, t,
						      o.pitch_err <= o.accuracy};
			}
	}
	return worst_case;
}

settings parse(int argc, char **argv)
{
	settings s;
	for (int i = 1; i < argc; ++i) {
		const std::string a = argv[i];
		auto value = [&]() -> unsigned long long {
			if (i + 1 >= argc) {
				std::fprintf(stderr, "%s needs a value\n", a.c_str());
				std::exit(2);
			}
			return std::strtoull(argv[++i], nullptr, 10);
		};
		if (a == "--parts")
			s.parts = value();
		else if (a == "--seed")
			s.seed = value();
		else if (a == "--measurements")
			s.measurements = value();
		else if (a == "--capture-samples")
			s.capture_samples = value();
		else if (a == "--axes")
			s.axes = static_cast<unsigned>(value());
		else {
			std::fprintf(stderr, "usage: %s [--parts N] [--seed S] [--measurements K] "
					     "[--capture-samples N] [--axes 2|3]\n", argv[0]);
			std::exit(2);
		}
	}
	if (s.parts < 1 || s.measurements < 1 || s.capture_samples < 1 ||
	    (s.axes != 2 && s.axes != 3)) {
		std::fprintf(stderr, "bad arguments\n");
		std::exit(2);
	}
	return s;
}

} // namespace

int main(int argc, char **argv)
{
	const settings s = parse(argc, argv);
	const auto start = std::chrono::steady_clock::now();

	procedure uncal{"(a) uncalibrated, 1 sample", 1, "7.4", 7.4, {}, {}, 0, 0, {}, 0, false};
	procedure article{"(b) article: flip + 3-point offset tempco, 100x", 100, "1.28", 1.28,
			  {}, {}, 0, 0, {}, 0, false};
	procedure best{s.axes == 3 ? "(c) six-position + offset/gain tempco + linearity, 1000x"
				   : "(c) flip + offset/gain tempco + linearity, 1000x",
		       1000, "-", 0.5, {}, {}, 0, 0, {}, 0, false};
	procedure *procs[] = {&uncal, &article, &best};
	// Only for the Accuracy check: simpler procedures, and (b), (c) aged.
	procedure zero{"(d) zero: level at 25 degC, 100x", 100, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	procedure flip{"(e) flip at 25 degC, no tempco, 100x", 100, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	procedure article_aged{"(b) aged: at the end of the ageing time", 100, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	procedure best_aged{"(c) aged: at the end of the ageing time", 1000, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	article_aged.aged = best_aged.aged = true;
	// The part model's own ageing drift is small; these rows give each part an
	// ageing offset as large as the bound's stress-and-ageing term allows (uniform
	// within ±10 mg per axis, as the service-life bench draws it), after calibration.
	procedure article_offset{"(b) + ageing offset uniform +-10 mg per axis", 100, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	procedure best_offset{"(c) + ageing offset uniform +-10 mg per axis", 1000, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	procedure floor{"floor: a bound knowing the ageing offset's law", 0, "-", 0.0, {}, {}, 0, 0, {}, 0, false};
	procedure *honesty[] = {&uncal, &zero, &flip, &article, &best, &article_aged, &best_aged,
				&article_offset, &best_offset};
	constexpr double ageing_offset_limit = 0.010; // g
	const auto ageing = std::chrono::duration_cast<std::chrono::nanoseconds>(tilt::error_model{}.ageing_time);

	// The measurement conditions come from their own stream, so they do not
	// depend on what the parts or the noise draw.
	tilt::noise_generator conditions(s.seed ^ 0x5bd1e995u);
	tilt::noise_generator offsets(s.seed ^ 0x27d4eb2fu); // the ageing offsets, apart too
	for (std::size_t i = 0; i < s.parts; ++i) {
		const part_source src{s.seed + i, nullptr, s.axes, {}};
		noise_seeds noise(src.seed);
		const tilt::calibration none;
		const tilt::calibration cal_b = article_calibration(s, src, noise);
		const tilt::calibration cal_c = best_calibration(s, src, noise);
		const tilt::calibration cal_d = zero_calibration(s, src, noise);
		const tilt::calibration cal_e = flip_calibration(s, src, noise);
		part_source old = src;
		old.age = ageing;
		std::array<double, 3> offset{};
		for (std::size_t a = 0; a < s.axes; ++a)
			offset[a] = offsets.uniform(-ageing_offset_limit, ageing_offset_limit);
		for (std::size_t k = 0; k < s.measurements; ++k) {
			const tilt::orientation pose{tilt::degrees(conditions.uniform(-30.0, 30.0)),
						     tilt::degrees(conditions.uniform(-30.0, 30.0))};
			const double t = conditions.uniform(-40.0, 105.0);
			record(uncal, measure(src, noise.next(), none, pose, t, uncal.average_n));
			record(article, measure(src, noise.next(), cal_b, pose, t, article.average_n));
			record(best, measure(src, noise.next(), cal_c, pose, t, best.average_n));
			record(zero, measure(src, noise.next(), cal_d, pose, t, zero.average_n));
			record(flip, measure(src, noise.next(), cal_e, pose, t, flip.average_n));
			record(article_aged, measure(old, noise.next(), cal_b, pose, t, article.average_n));
			record(best_aged, measure(old, noise.next(), cal_c, pose, t, best.average_n));
			// Noise seeds of their own: the rows above draw what they drew before.
			const std::uint64_t own = (src.seed ^ 0xa5a5a5a5a5a5a5a5ull) * 1000003ull + 2 * k;
			record(article_offset, measure(src, own, cal_b, pose, t, article.average_n, offset));
			record(best_offset, measure(src, own + 1, cal_c, pose, t, best.average_n, offset));
			record(floor, oracle(s.axes, pose, offset, ageing_offset_limit));
		}
	}

	const corner_kind corners[] = {
		{"ADXC1500, pitch = asin(x)", 2, {1, 1, 0}, true},
		{"ADXC1501, atan2(x, |y,z|)", 3, {1, 1, -1}, false},
	};
	corner_result corner_results[2][3];
	for (std::size_t c = 0; c < 2; ++c)
		for (std::size_t k = 0; k < 3; ++k)
			corner_results[c][k] = corner(s, corners[c], *procs[k]);
	const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

	std::printf("Accuracy Monte Carlo: %zu simulated %s parts (seed %llu), %zu measurements each\n"
		    "at random pitch and roll in +-30 deg and temperature in -40..105 degC; "
		    "captures of %zu samples at 1 kHz,\neach capture and measurement with "
		    "noise of its own.\n\n",
		    s.parts, s.axes == 3 ? "ADXC1501" : "ADXC1500",
		    static_cast<unsigned long long>(s.seed), s.measurements, s.capture_samples);
	std::printf("Population (each Table 1 term drawn per part: Gaussian, 3 sigma = limit, "
		    "truncated)\n");
	std::printf("%-58s %9s %9s %9s %9s %8s %8s %8s\n", "procedure", "pitch max", "pitch p99",
		    "roll max", "roll p99", "target", "article", "covered");
	for (const procedure *p : procs)
		std::printf("%-58s %8.3f° %8.3f° %8.3f° %8.3f° %6s%.2g° %7s° %7.2f%%\n", p->name,
			    worst(p->pitch_err), percentile(p->pitch_err, 0.99), worst(p->roll_err),
			    percentile(p->roll_err, 0.99), "<= ", p->target, p->article,
			    100.0 * static_cast<double>(p->covered) / static_cast<double>(p->count));
	std::printf("'covered': share of measurements whose error is within the pipeline's live "
		    "accuracy estimate.\n\n");

	std::printf("Corner (every Table 1 term at its limit, signs aligned; worst over pitch -30..30 "
		    "deg and -40/25/85/105 degC,\nat the end of the ageing time, noise at its 6-sigma "
		    "peak 6*4 mg/sqrt(n); the 2-axis part's best calibration is a flip)\n");
	std::printf("%-50s %-26s %9s %13s %11s %12s %8s %8s\n", "procedure", "part", "pitch err",
		    "at", "x error", "asin(x err)", "article", "covered");
	for (std::size_t k = 0; k < 3; ++k)
		for (std::size_t c = 0; c < 2; ++c) {
			const auto &r = corner_results[c][k];
			char at[32];
			std::snprintf(at, sizeof at, "%+.0f°, %.0f °C", r.angle, r.temperature);
			std::printf("%-50.50s %-26s %8.2f° %13s %8.1f mg %11.2f° %7s° %8s\n",
				    procs[k]->name, corners[c].name, r.pitch_err, at, r.tilt_axis_mg,
				    deg_of(std::fabs(r.tilt_axis_mg) / 1000.0), procs[k]->article,
				    r.covered ? "yes" : "no");
		}
	std::printf("Table 1 adds each term at its own worst (sensitivity 30 mg is its value at 1 g) "
		    "and converts the\nsum at level, asin(129 mg) = 7.4 deg, asin(22.4 mg) = 1.28 deg: "
		    "'asin(x err)' is that conversion of the\nsimulated corner's tilt-axis error. At "
		    "+-30 deg, where the nonlinearity peaks, the sensitivity adds\n3 %% of 0.5 g = 15 "
		    "mg (not 30), and asin is 1/cos(30) = 1.15x steeper than at level, so the real\n"
		    "pitch error differs from the article's conversion. The tri-axis formula also "
		    "sees z's errors.\n'covered' is mostly 'no' here: the corner's noise is a constant "
		    "peak, invisible to the live\nestimate's noise measurement, and the ageing drift is "
		    "past what it assumes for a calibrated part.\n");
	std::printf("The population's worst case is below the corner's: its terms are drawn "
		    "independently, so a part\nwith all of them at their limit and of the same "
		    "sign, measured at the one angle and temperature\nwhere they peak, is a "
		    "vanishingly rare draw (the noise alone at 6 sigma: 2e-9 per reading).\n\n");

	// The live Accuracy against the simulated errors. Pitch and roll errors are
	// pooled: Accuracy claims each of them is within it at 99 %.
	struct honesty_figures {
		double coverage = 0.0;      // % of pitch and roll errors within Accuracy
		double both = 0.0;          // % of readings with both within it
		double median_acc = 0.0;
		double median_err = 0.0;
		double ratio = 0.0;
	};
	auto honesty_of = [](const procedure &p) {
		honesty_figures h;
		std::vector<double> err = p.pitch_err;
		err.insert(err.end(), p.roll_err.begin(), p.roll_err.end());
		h.coverage = 100.0 * static_cast<double>(p.angles_covered) / static_cast<double>(2 * p.count);
		h.both = 100.0 * static_cast<double>(p.covered) / static_cast<double>(p.count);
		h.median_acc = percentile(p.accuracy, 0.5);
		h.median_err = percentile(err, 0.5);
		h.ratio = h.median_err > 0.0 ? h.median_acc / h.median_err : 0.0;
		return h;
	};
	constexpr double coverage_target = 99.0, ratio_target = 2.0;
	std::printf("Accuracy honesty: the live Accuracy (a 99 %% bound on each of pitch and roll) "
		    "against the simulated errors\n");
	std::printf("%-50s %9s %9s %8s %8s %7s %9s %9s\n", "procedure", "covered", "both", "med acc",
		    "med err", "ratio", "coverage", "ratio");
	for (const procedure *p : honesty) {
		const auto h = honesty_of(*p);
		std::printf("%-50.50s %8.2f%% %8.2f%% %7.3f° %7.3f° %7.2f %9s %9s\n", p->name, h.coverage,
			    h.both, h.median_acc, h.median_err, h.ratio,
			    h.coverage >= coverage_target ? "met" : "NOT MET",
			    h.ratio <= ratio_target ? "met" : "NOT MET");
	}
	{
		const auto h = honesty_of(floor);
		std::printf("%-50.50s %8.2f%% %8.2f%% %7.3f° %7.3f° %7.2f %9s %9s\n", floor.name, h.coverage,
			    h.both, h.median_acc, h.median_err, h.ratio, "-", "(floor)");
	}
	std::printf("'covered': pitch and roll errors within Accuracy (target >= %.0f %%); 'both': "
		    "readings with both within it;\n'ratio': median Accuracy / median |error| (target "
		    "<= %.0f). The aged rows measure the parts of (b) and (c) at the end\nof their "
		    "ageing time (the drift's ageing share fully developed, untracked); the '+ ageing "
		    "offset'\nrows give each part an offset after calibration as large as the bound's "
		    "ageing term allows. A Gaussian "
		    "error's 99 %% bound is\n3.8x its median (2.576 / 0.674), a uniform one's 2.0x: "
		    "ratio <= 2 with 99 %% coverage needs errors flatter than uniform.\nThe floor row: "
		    "the same poses and offsets on a part with no other error, under a bound that knows\n"
		    "the offset's law exactly (the 99 %% quantile of its uniform terms carried to the "
		    "angle): the least\nratio of a bound that holds at 99 %% for every reading. At a tilt two "
		    "axes carry the offset into one angle,\nand their sum is less flat than one "
		    "uniform.\n\n",
		    coverage_target, ratio_target);

	// The summary: every figure against its target and the article's. The corner
	// of (a) and (b) is the article's own worst case: its target is to reproduce
	// the article's figure (within 25 %); every other figure has a bound.
	std::printf("Summary (degrees)                                          measured  article  target       status\n");
	auto bound = [](const char *what, double v, const char *art, double target) {
		std::printf("  %-56s %7.3f %8s  <= %-7.2f  %s\n", what, v, art, target,
			    v <= target ? "met" : "NOT MET");
	};
	auto reproduce = [](const char *what, double v, double art) {
		const double dev = 100.0 * (v - art) / art;
		std::printf("  %-56s %7.3f %8.2f  ~= article  %s (%+.0f %%)\n", what, v, art,
			    std::fabs(dev) <= 25.0 ? "reproduced" : "NOT REPRODUCED", dev);
	};
	const char *labels[] = {"(a) uncalibrated", "(b) article's method", "(c) best pipeline"};
	const double article_deg[] = {7.4, 1.28, 1.28};
	for (std::size_t k = 0; k < 3; ++k) {
		const procedure &p = *procs[k];
		std::string l = std::string(labels[k]) + ", population worst pitch";
		bound(l.c_str(), worst(p.pitch_err), p.article, p.target);
		l = std::string(labels[k]) + ", population worst roll";
		bound(l.c_str(), worst(p.roll_err), p.article, p.target);
		for (std::size_t c = 0; c < 2; ++c) {
			l = std::string(labels[k]) + ", corner " + corners[c].name;
			if (k < 2 && corners[c].article_formula)
				reproduce(l.c_str(), corner_results[c][k].pitch_err, article_deg[k]);
			else if (k < 2) // z's errors add: beyond the article's single axis
				std::printf("  %-56s %7.3f %8.2f  -          (z adds; not Table 1's "
					    "formula)\n", l.c_str(), corner_results[c][k].pitch_err,
					    article_deg[k]);
			else // better than the article's method on the same worst case
				bound(l.c_str(), corner_results[c][k].pitch_err, "-", article_deg[k]);
		}
	}
	for (const procedure *p : honesty) {
		const auto h = honesty_of(*p);
		std::string l = std::string(p->name).substr(0, 36) + ": Accuracy covers";
		std::printf("  %-56s %6.2f%% %8s  >= %-5.0f%%   %s\n", l.c_str(), h.coverage, "-",
			    coverage_target, h.coverage >= coverage_target ? "met" : "NOT MET");
		l = std::string(p->name).substr(0, 36) + ": median acc/err";
		std::printf("  %-56s %7.2f %8s  <= %-7.0f  %s\n", l.c_str(), h.ratio, "-", ratio_target,
			    h.ratio <= ratio_target ? "met" : "NOT MET");
	}
	std::printf("  Targets: the population within Table 1's worst cases (7.4, 1.28 deg), the "
		    "best pipeline within 0.5 deg;\n  the corner reproduces the article's worst "
		    "case, and the best pipeline beats the article's method on it.\n");
	std::printf("Monte Carlo time: %.1f s\n", secs);
	return 0;
}
