// SPDX-License-Identifier: MIT
// Accuracy Monte Carlo: a population of simulated parts drawn from the article's
// error model, each calibrated through the code tiltd runs (dummy backend →
// orientation_capture → calibrate) and then measured at random angles and
// temperatures through tilt::pipeline. Prints the worst-case and 99th-percentile
// tilt error of three procedures beside the article's Table 1.
//
// Usage: bench_accuracy_mc [--parts N] [--seed S] [--measurements K]
//                          [--capture-samples N] [--axes 2|3]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tilt/calibrate.hpp"
#include "tilt/capture.hpp"
#include "tilt/dummy_backend.hpp"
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

tilt::dummy_config base_config(const settings &s, std::uint64_t part_seed, double temperature)
{
	tilt::dummy_config cfg;
	cfg.accel_axes = s.axes;
	cfg.seed = part_seed;
	cfg.temperature = tilt::celsius(temperature);
	return cfg;
}

tilt::capture_result capture(const settings &s, std::uint64_t part_seed, position where,
			     double temperature)
{
	auto cfg = base_config(s, part_seed, temperature);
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

tilt::calibrate_options options_for(const tilt::dummy_backend &sim, tilt::calibration_method m)
{
	tilt::calibrate_options o;
	o.method = m;
	o.model = sim.info().model;
	o.serial = sim.info().serial;
	o.accel_axes = sim.info().accel_axes;
	o.created = "2024-05-01T00:00:00Z";
	return o;
}

// The article: ±1 g flip at ambient for offset and gain, and the offset at hot and
// cold (level) for the three-point temperature compensation of the offset.
tilt::calibration article_calibration(const settings &s, std::uint64_t seed,
				      const tilt::dummy_backend &sim)
{
	std::vector<tilt::capture_result> caps;
	for (const auto &p : flips(s.axes))
		caps.push_back(capture(s, seed, p, ambient));
	caps.push_back(capture(s, seed, {kind::level, {}}, hot));
	caps.push_back(capture(s, seed, {kind::level, {}}, cold));
	return tilt::calibrate(caps, options_for(sim, tilt::calibration_method::flip));
}

// Beyond it: ±1 g on every axis at all three temperatures (offset and gain over
// temperature; six-position with cross-axis on a 3-axis part) and angle captures
// at ambient for the linearity fit.
tilt::calibration best_calibration(const settings &s, std::uint64_t seed,
				   const tilt::dummy_backend &sim)
{
	std::vector<tilt::capture_result> caps;
	for (double t : {ambient, hot, cold})
		for (const auto &p : flips(s.axes))
			caps.push_back(capture(s, seed, p, t));
	for (double a : {-30.0, -20.0, -10.0, 10.0, 20.0, 30.0})
		caps.push_back(capture(s, seed, {kind::angle, tilt::degrees(a)}, ambient));
	return tilt::calibrate(caps, options_for(sim, tilt::calibration_method::automatic));
}

struct procedure {
	const char *name;
	std::size_t average_n;
	std::vector<double> pitch_err;
	std::vector<double> roll_err;
	std::size_t covered = 0; // |error| within the live accuracy estimate
	std::size_t count = 0;
};

void measure(const settings &s, std::uint64_t seed, const tilt::calibration &cal,
	     tilt::orientation pose, double temperature, procedure &proc)
{
	auto cfg = base_config(s, seed, temperature);
	cfg.start = pose;
	tilt::dummy_backend sim(cfg);
	tilt::pipeline_config pc;
	pc.average_n = proc.average_n;
	tilt::pipeline p(pc, cal);
	std::size_t n = 0;
	const tilt::sample_sink sink = [&](const tilt::sample &x) {
		p.push(x);
		++n;
	};
	while (n < proc.average_n)
		sim.read(sink, proc.average_n - n);
	const auto r = p.current_reading();
	const double ep = std::fabs(r.pitch.value() - pose.pitch.value());
	const double er = std::fabs(r.roll.value() - pose.roll.value());
	proc.pitch_err.push_back(ep);
	proc.roll_err.push_back(er);
	proc.covered += std::max(ep, er) <= r.accuracy.value() ? 1 : 0;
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

	procedure uncal{"(a) uncalibrated, 1 sample", 1, {}, {}, 0, 0};
	procedure article{"(b) article: flip + 3-point offset tempco, 100x", 100, {}, {}, 0, 0};
	procedure best{s.axes == 3 ? "(c) six-position + offset/gain tempco + linearity, 1000x"
				   : "(c) flip + offset/gain tempco + linearity, 1000x",
		       1000, {}, {}, 0, 0};

	// The measurement conditions come from their own stream, so they do not
	// depend on what the parts or the noise draw.
	tilt::noise_generator conditions(s.seed ^ 0x5bd1e995u);
	for (std::size_t i = 0; i < s.parts; ++i) {
		const std::uint64_t seed = s.seed + i;
		tilt::dummy_backend probe(base_config(s, seed, ambient));
		const tilt::calibration none;
		const tilt::calibration cal_b = article_calibration(s, seed, probe);
		const tilt::calibration cal_c = best_calibration(s, seed, probe);
		for (std::size_t k = 0; k < s.measurements; ++k) {
			const tilt::orientation pose{tilt::degrees(conditions.uniform(-30.0, 30.0)),
						     tilt::degrees(conditions.uniform(-30.0, 30.0))};
			const double t = conditions.uniform(-40.0, 105.0);
			measure(s, seed, none, pose, t, uncal);
			measure(s, seed, cal_b, pose, t, article);
			measure(s, seed, cal_c, pose, t, best);
		}
	}
	const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

	std::printf("Accuracy Monte Carlo: %zu simulated %s parts (seed %llu), %zu measurements each\n"
		    "at random pitch and roll in +-30 deg and temperature in -40..105 degC; "
		    "captures of %zu samples at 1 kHz.\n\n",
		    s.parts, s.axes == 3 ? "ADXC1501" : "ADXC1500",
		    static_cast<unsigned long long>(s.seed), s.measurements, s.capture_samples);
	std::printf("%-58s %9s %9s %9s %9s %9s %8s\n", "procedure", "pitch max", "pitch p99",
		    "roll max", "roll p99", "article", "covered");
	const struct {
		procedure *p;
		const char *article;
	} rows[] = {{&uncal, "7.4"}, {&article, "1.28"}, {&best, "-"}};
	for (const auto &row : rows) {
		const auto &p = *row.p;
		std::printf("%-58s %8.3f° %8.3f° %8.3f° %8.3f° %8s° %7.2f%%\n", p.name, worst(p.pitch_err),
			    percentile(p.pitch_err, 0.99), worst(p.roll_err), percentile(p.roll_err, 0.99),
			    row.article, 100.0 * static_cast<double>(p.covered) / static_cast<double>(p.count));
	}
	std::printf("\n'covered': share of measurements whose error is within the pipeline's live "
		    "accuracy estimate.\n"
		    "The article's figures are arithmetic worst cases: every Table 1 term at its limit "
		    "with the same sign\nat once, sensitivity counted in full at any angle, 6-sigma "
		    "noise. Here each term is drawn per part\n(Gaussian, 3 sigma = limit, truncated) and "
		    "measured where it happens to be, so a population's\nworst case stays below them.\n");
	std::printf("Monte Carlo time: %.1f s\n", secs);
	return 0;
}
