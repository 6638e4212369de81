// SPDX-License-Identifier: MIT
// Google Benchmark of the per-sample path: tilt::pipeline::push (ns/sample) and a
// full reading (current_reading: inclination and the accuracy estimate), on
// samples of a simulated part through a three-point calibration.
#include <cstddef>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_samples.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/pipeline.hpp"

namespace {

void bm_push(benchmark::State &state)
{
	const auto samples = tilt_bench::simulated_samples(4096);
	tilt::pipeline_config cfg;
	cfg.mode = state.range(0) ? tilt::averaging_mode::block : tilt::averaging_mode::running;
	tilt::pipeline p(cfg, tilt_bench::typical_calibration());
	std::size_t i = 0;
	for (auto _ : state) {
		benchmark::DoNotOptimize(p.push(samples[i]));
		i = (i + 1) & (samples.size() - 1);
	}
	state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(bm_push)->ArgName("block")->Arg(0)->Arg(1);

void bm_reading(benchmark::State &state)
{
	const auto samples = tilt_bench::simulated_samples(4096);
	tilt::pipeline p({}, tilt_bench::typical_calibration());
	for (const auto &s : samples)
		p.push(s);
	for (auto _ : state)
		benchmark::DoNotOptimize(p.current_reading());
	state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(bm_reading);

// What tiltd does per sample at 1 kHz when it publishes at 10 Hz: push every
// sample, read every 100th.
void bm_push_and_read(benchmark::State &state)
{
	const auto samples = tilt_bench::simulated_samples(4096);
	tilt::pipeline p({}, tilt_bench::typical_calibration());
	std::size_t i = 0;
	for (auto _ : state) {
		p.push(samples[i]);
		if (i % 100 == 0)
			benchmark::DoNotOptimize(p.current_reading());
		i = (i + 1) & (samples.size() - 1);
	}
	state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(bm_push_and_read);

// The simulated sensor itself (part model, noise, quantisation): what tiltd on the
// dummy backend spends per sample besides the pipeline, to read its CPU share.
void bm_dummy_sample(benchmark::State &state)
{
	tilt::dummy_config cfg;
	cfg.start = {tilt::degrees(3.0), tilt::degrees(-1.0)};
	tilt::dummy_backend sim(cfg);
	double sink = 0.0;
	const tilt::sample_sink take = [&sink](const tilt::sample &s) { sink += s.accel[0].value(); };
	for (auto _ : state)
		sim.read(take, 1);
	benchmark::DoNotOptimize(sink);
	state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(bm_dummy_sample);

} // namespace

BENCHMARK_MAIN();
