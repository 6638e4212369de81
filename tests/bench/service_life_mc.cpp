// SPDX-License-Identifier: MIT
// Service-life Monte Carlo of the in-service offset tracker: simulated parts
// calibrated at the end of line (the best pipeline: six-position or flip, offset
// and gain over three temperatures, linearity), then an ageing offset of up to
// ±10 mg per axis appears that no end-of-line calibration can know, then a history
// of parkings, then measurements at random angles within ±30° over −40…+105 °C —
// with and without the tracker's correction, on the same samples.
//
// The history: each parking is a drive (0.3 g of vibration, 0.3 s) and then the
// part at rest (4 s at 1 kHz) on a slope of everyday steepness — |slope| drawn
// Gaussian with σ = 4°, clipped at 10° (one parking in ten on 10…15°) — at a random
// heading, so the pitch and roll the part sees vary with the heading. The die
// temperature of each parking is drawn over the range in use (−40…105 °C, all
// seasons and parkings right after a hot drive). Every sample goes through the
// code tiltd runs: tilt::pipeline, the stationary periods, the tracker.
//
// Usage: bench_service_life_mc [--parts N] [--parkings K] [--seed S] [--measurements M]
//                              [--narrow]   (history only at -10…40 °C)
//                              [--dump FILE] (a CSV of every tracked 3-axis measurement)
#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "tilt/calibrate.hpp"
#include "tilt/capture.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/offset_tracking.hpp"
#include "tilt/part_model.hpp"
#include "tilt/pipeline.hpp"

namespace {

using tilt::position;
using kind = tilt::position::kind;

struct settings {
	std::size_t parts = 200;
	std::size_t parkings = 300;
	std::uint64_t seed = 20241215;
	std::size_t measurements = 8;
	bool narrow = false;
	std::size_t capture_samples = 500;
	std::string dump; // a CSV of every tracked 3-axis measurement, for analysis
};

constexpr double ambient = 25.0, hot = 85.0, cold = -40.0;
constexpr double ageing_limit_mg = 10.0;

tilt::capture_result capture(const settings &s, const tilt::part &p, std::uint64_t noise,
			     position where, double temperature)
{
	tilt::dummy_config cfg;
	cfg.accel_axes = p.accel_axes;
	cfg.custom_part = p;
	cfg.noise_seed = noise;
	cfg.temperature = tilt::celsius(temperature);
	cfg.gravity = where.expected();
	tilt::dummy_backend sim(cfg);
	tilt::orientation_capture cap(where, s.capture_samples);
	const tilt::sample_sink sink = [&cap](const tilt::sample &x) { cap.push(x); };
	while (!cap.finished())
		sim.read(sink, 64);
	return cap.result();
}

// The best procedure of accuracy_mc.cpp (c), at the end of line (age 0).
tilt::calibration end_of_line(const settings &s, const tilt::part &p, std::uint64_t &noise)
{
	std::vector<position> flips{{kind::x_up, {}}, {kind::x_down, {}}, {kind::y_up, {}},
				    {kind::y_down, {}}};
	if (p.accel_axes == 3) {
		flips.push_back({kind::z_up, {}});
		flips.push_back({kind::z_down, {}});
	} else {
		flips.push_back({kind::level, {}});
	}
	std::vector<tilt::capture_result> caps;
	for (double t : {ambient, hot, cold})
		for (const auto &w : flips)
			caps.push_back(capture(s, p, ++noise, w, t));
	for (double a : {-30.0, -20.0, -10.0, 10.0, 20.0, 30.0}) {
		caps.push_back(capture(s, p, ++noise, {kind::angle, tilt::degrees(a)}, ambient));
		caps.push_back(capture(s, p, ++noise, {kind::roll, tilt::degrees(a)}, ambient));
	}
	tilt::calibrate_options o;
	o.method = tilt::calibration_method::automatic;
	o.model = p.model;
	o.serial = p.serial;
	o.accel_axes = p.accel_axes;
	o.created = "2024-05-01T00:00:00Z";
	return tilt::calibrate(caps, o);
}

// Samples of the part in service: its own errors at the die temperature plus the
// ageing offset, through part::measure (the dummy backend's model).
class service_part {
public:
	service_part(const tilt::part &p, const std::array<double, 3> &ageing_g, std::uint64_t noise)
		: part_(p), ageing_(ageing_g), rng_(noise)
	{
	}

	void set_temperature(double t)
	{
		t_ = t;
		for (std::size_t i = 0; i < 3; ++i)
			offsets_[i] = part_.offset(i, tilt::celsius(t), {}) + tilt::g_force(ageing_[i]);
	}

	tilt::sample next(const std::array<tilt::g_force, 3> &a, double vibration_g)
	{
		time_ += std::chrono::milliseconds(1);
		std::array<tilt::g_force, 3> in = a;
		if (vibration_g > 0.0)
			for (auto &x : in)
				x += tilt::g_force(vibration_g * (2.0 * rng_.uniform() - 1.0));
		return part_.measure(in, offsets_, tilt::celsius(t_), time_, rng_, tilt::deg_per_s(0.0));
	}

private:
	const tilt::part &part_;
	std::array<double, 3> ageing_;
	tilt::noise_generator rng_;
	std::array<tilt::g_force, 3> offsets_{};
	double t_ = 25.0;
	std::chrono::nanoseconds time_{};
};

// The errors of one kind of measurement, and the live Accuracy claimed for each.
struct errors {
	std::vector<double> pitch, roll, accuracy;
	std::size_t covered = 0; // pitch and roll errors within their reading's Accuracy
	void add(double p, double r, double acc)
	{
		pitch.push_back(std::fabs(p));
		roll.push_back(std::fabs(r));
		accuracy.push_back(acc);
		covered += (std::fabs(p) <= acc) + (std::fabs(r) <= acc);
	}
};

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

struct population {
	errors without, with;
	std::array<std::size_t, 3> tracked{}; // parts with the axis tracked at 25 °C
	std::vector<double> residual_mg;      // |ageing − correction| per tracked axis, at 25 °C
	std::size_t periods_used = 0, periods_seen = 0;
	std::size_t parts = 0;
};

void run_part(const settings &s, unsigned axes, std::size_t index, population &pop,
	      tilt::noise_generator &conditions, std::FILE *dump)
{
	const std::uint64_t seed = s.seed + index;
	const tilt::part p = tilt::draw_part(tilt::error_model{}, seed, axes);
	std::uint64_t noise = seed * 0x9e3779b97f4a7c15ull;
	const tilt::calibration cal = end_of_line(s, p, noise);

	std::array<double, 3> ageing{};
	for (std::size_t i = 0; i < axes; ++i)
		ageing[i] = conditions.uniform(-ageing_limit_mg, ageing_limit_mg) / 1000.0;
	service_part sp(p, ageing, ++noise);

	tilt::pipeline_config pc;
	pc.average_n = 1000;
	tilt::pipeline tracked(pc, cal);
	tilt::offset_tracking tracking{tilt::offset_tracker({}, axes)};
	for (std::size_t k = 0; k < s.parkings; ++k) {
		double slope = std::fabs(conditions.gaussian() * 4.0);
		if (slope > 10.0)
			slope = 10.0;
		if (conditions.uniform() < 0.1)
			slope = conditions.uniform(10.0, 15.0);
		const double heading = conditions.uniform(0.0, 2.0 * std::numbers::pi);
		const tilt::orientation pose{tilt::degrees(slope * std::cos(heading)),
					     tilt::degrees(slope * std::sin(heading))};
		const double t = s.narrow ? conditions.uniform(-10.0, 40.0) : conditions.uniform(-40.0, 105.0);
		sp.set_temperature(t);
		const auto g = tilt::gravity_in_sensor_frame(pose);
		for (int n = 0; n < 300; ++n) {
			const auto x = sp.next(g, 0.3);
			tracked.push(x);
			tracking.observe(x, tracked);
		}
		for (int n = 0; n < 4000; ++n) {
			const auto x = sp.next(g, 0.0);
			tracked.push(x);
			tracking.observe(x, tracked);
		}
	}
	tracking.finish(tracked);
	const auto &tr = tracking.tracker();
	pop.periods_used += tr.periods_used();
	pop.periods_seen += tr.periods_seen();
	const auto at25 = tr.at(tilt::celsius(25.0));
	for (std::size_t i = 0; i < axes; ++i)
		if (at25[i].tracked) {
			++pop.tracked[i];
			pop.residual_mg.push_back(std::fabs(ageing[i] - at25[i].offset.value()) * 1000.0);
		}

	// Measurements: the same samples through the calibration alone and through
	// the calibration with the tracker's correction.
	for (std::size_t m = 0; m < s.measurements; ++m) {
		const tilt::orientation pose{tilt::degrees(conditions.uniform(-30.0, 30.0)),
					     tilt::degrees(conditions.uniform(-30.0, 30.0))};
		sp.set_temperature(conditions.uniform(-40.0, 105.0));
		tilt::pipeline plain(pc, cal);
		tilt::pipeline corrected(pc, cal);
		corrected.set_offset_correction(tr.correction());
		const auto g = tilt::gravity_in_sensor_frame(pose);
		std::array<double, 3> raw{};
		double temp = 0.0;
		for (std::size_t n = 0; n < pc.average_n; ++n) {
			const auto x = sp.next(g, 0.0);
			plain.push(x);
			corrected.push(x);
			for (std::size_t i = 0; i < 3; ++i)
				raw[i] += x.accel[i].value() / static_cast<double>(pc.average_n);
			temp += x.temperature.value() / static_cast<double>(pc.average_n);
		}
		const auto a = plain.current_reading();
		const auto b = corrected.current_reading();
		if (dump && axes == 3) {
			// Per axis: what the calibration and the correction leave of the
			// mean (mg), and the tracker's 3σ there.
			const auto c = cal.apply({tilt::g_force(raw[0]), tilt::g_force(raw[1]),
						  tilt::g_force(raw[2])},
						 tilt::celsius(temp));
			const auto k = tr.correction().at(tilt::celsius(temp));
			std::fprintf(dump, "%zu,%.2f,%.3f,%.3f,%.5f,%.5f,%.5f", index, temp,
				     pose.pitch.value(), pose.roll.value(), b.pitch.value() - pose.pitch.value(),
				     b.roll.value() - pose.roll.value(), b.accuracy.value());
			for (std::size_t i = 0; i < 3; ++i)
				std::fprintf(dump, ",%.4f,%.4f,%.4f",
					     (c[i].value() - g[i].value() - k[i].offset.value()) * 1000.0,
					     k[i].uncertainty.value(), cal.residual_near(static_cast<unsigned>(i), c[i]).value());
			std::fprintf(dump, "\n");
		}
		pop.without.add(a.pitch.value() - pose.pitch.value(), a.roll.value() - pose.roll.value(),
				a.accuracy.value());
		pop.with.add(b.pitch.value() - pose.pitch.value(), b.roll.value() - pose.roll.value(),
			     b.accuracy.value());
	}
	++pop.parts;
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
		else if (a == "--parkings")
			s.parkings = value();
		else if (a == "--seed")
			s.seed = value();
		else if (a == "--measurements")
			s.measurements = value();
		else if (a == "--narrow")
			s.narrow = true;
		else if (a == "--dump" && i + 1 < argc)
			s.dump = argv[++i];
		else {
			std::fprintf(stderr, "usage: %s [--parts N] [--parkings K] [--seed S] "
					     "[--measurements M] [--narrow] [--dump FILE]\n", argv[0]);
			std::exit(2);
		}
	}
	if (s.parts < 1 || s.measurements < 1) {
		std::fprintf(stderr, "bad arguments\n");
		std::exit(2);
	}
	return s;
}

void print_row(const char *what, const errors &e, const char *target)
{
	const double w = std::max(worst(e.pitch), worst(e.roll));
	std::printf("  %-40s %8.3f° %8.3f° %8.3f° %8.3f° %8.3f°  %s\n", what, worst(e.pitch),
		    percentile(e.pitch, 0.99), worst(e.roll), percentile(e.roll, 0.99), w, target);
}

// The Accuracy against the errors of the same readings, as accuracy_mc.cpp prints
// it for the end-of-line procedures: here on parts whose ageing offset is as large
// as the bound's ageing term allows, which the part model's own ageing is not.
void print_honesty(const char *what, const errors &e)
{
	constexpr double coverage_target = 99.0, ratio_target = 2.0;
	std::vector<double> err = e.pitch;
	err.insert(err.end(), e.roll.begin(), e.roll.end());
	const double coverage = err.empty() ? 0.0 : 100.0 * static_cast<double>(e.covered) /
							   static_cast<double>(err.size());
	const double acc = percentile(e.accuracy, 0.5), med = percentile(err, 0.5);
	const double ratio = med > 0.0 ? acc / med : 0.0;
	std::printf("  %-40s %8.2f%% %7.3f° %7.3f° %6.2f  coverage %s, ratio %s\n", what, coverage,
		    acc, med, ratio, coverage >= coverage_target ? "met" : "NOT MET",
		    ratio <= ratio_target ? "met" : "NOT MET");
}

} // namespace

int main(int argc, char **argv)
{
	const settings s = parse(argc, argv);
	const auto start = std::chrono::steady_clock::now();
	// The dump file, closed on every way out of main.
	const std::unique_ptr<std::FILE, int (*)(std::FILE *)> dump_file(
		s.dump.empty() ? nullptr : std::fopen(s.dump.c_str(), "w"), &std::fclose);
	if (!s.dump.empty() && !dump_file) {
		std::fprintf(stderr, "--dump %s: %s\n", s.dump.c_str(), std::strerror(errno));
		return 1;
	}
	std::FILE *dump = dump_file.get();
	if (dump)
		std::fprintf(dump, "part,temp_c,pitch,roll,err_pitch,err_roll,accuracy,"
				   "ex_mg,ux_mg,rx_mg,ey_mg,uy_mg,ry_mg,ez_mg,uz_mg,rz_mg\n");
	population pop[2]; // 3-axis, 2-axis
	const unsigned axes_of[2] = {3, 2};
	for (std::size_t k = 0; k < 2; ++k) {
		// The same conditions for both kinds of part.
		tilt::noise_generator conditions(s.seed ^ 0x2545f4914f6cdd1dull);
		for (std::size_t i = 0; i < s.parts; ++i)
			run_part(s, axes_of[k], i, pop[k], conditions, dump);
	}
	const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

	std::printf("Service-life Monte Carlo: %zu parts of each kind (seed %llu), best end-of-line "
		    "calibration, then an\nageing offset uniform within ±%.0f mg per axis, then %zu "
		    "parkings (|slope| Gaussian σ 4° clipped at 10°,\none in ten 10…15°, random "
		    "heading; die temperature %s), then %zu measurements per part\nat random pitch "
		    "and roll in ±30° and temperature in -40…105 °C, 1000 samples each.\n\n",
		    s.parts, static_cast<unsigned long long>(s.seed), ageing_limit_mg, s.parkings,
		    s.narrow ? "-10…40 °C only" : "over -40…105 °C", s.measurements);
	std::printf("  %-40s %9s %9s %9s %9s %9s\n", "", "pitch max", "pitch p99", "roll max",
		    "roll p99", "worst");
	print_row("ADXC1501 (3-axis), calibration alone", pop[0].without, "");
	print_row("ADXC1501 (3-axis), with offset tracking", pop[0].with,
		  std::max(worst(pop[0].with.pitch), worst(pop[0].with.roll)) <= 0.3
			  ? "target <= 0.3°: met"
			  : "target <= 0.3°: NOT MET");
	print_row("ADXC1500 (2-axis), calibration alone", pop[1].without, "");
	print_row("ADXC1500 (2-axis), with offset tracking", pop[1].with,
		  "(no |a| = 1 g constraint: nothing corrected)");
	std::printf("\nAccuracy honesty in service (the live Accuracy of each measurement above "
		    "against its error;\ntargets: covered >= 99 %%, median Accuracy / median |error| "
		    "<= 2):\n  %-40s %9s %8s %8s %6s\n", "", "covered", "med acc", "med err", "ratio");
	print_honesty("ADXC1501 (3-axis), calibration alone", pop[0].without);
	print_honesty("ADXC1501 (3-axis), with offset tracking", pop[0].with);
	print_honesty("ADXC1500 (2-axis), calibration alone", pop[1].without);
	const auto &p3 = pop[0];
	std::printf("\n3-axis tracker at 25 °C: x tracked on %zu/%zu parts, y %zu, z %zu; "
		    "|ageing offset − correction| median %.2f mg, p99 %.2f mg, max %.2f mg;\n"
		    "%.1f stationary periods used per part (of %.1f seen).\n",
		    p3.tracked[0], p3.parts, p3.tracked[1], p3.tracked[2],
		    percentile(p3.residual_mg, 0.5), percentile(p3.residual_mg, 0.99),
		    worst(p3.residual_mg),
		    static_cast<double>(p3.periods_used) / static_cast<double>(p3.parts),
		    static_cast<double>(p3.periods_seen) / static_cast<double>(p3.parts));
	std::printf("(The correction also takes up what the end-of-line calibration left of the "
		    "part's own drift over\ntemperature, so |ageing − correction| is not its error "
		    "alone.)\nService-life Monte Carlo time: %.1f s\n", secs);
	return 0;
}
