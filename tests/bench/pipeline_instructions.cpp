// SPDX-License-Identifier: MIT
// A driver for callgrind: pushes N samples through tilt::pipeline (reading every
// 100th, as tiltd does at 10 Hz). scripts/bench.sh runs it under
// `valgrind --tool=callgrind` with two values of N and divides the difference of
// the instruction counts by the difference of N, so setup cost cancels.
//
// Usage: bench_pipeline_instructions N [READ_EVERY]   (default 100; 0: never read)
#include <cstdio>
#include <cstdlib>

#include "bench_samples.hpp"
#include "tilt/pipeline.hpp"

int main(int argc, char **argv)
{
	if (argc != 2 && argc != 3) {
		std::fprintf(stderr, "usage: %s SAMPLES [READ_EVERY]\n", argv[0]);
		return 2;
	}
	const auto n = std::strtoull(argv[1], nullptr, 10);
	const auto every = argc == 3 ? std::strtoull(argv[2], nullptr, 10) : 100ull;
	// The same 4096 samples over and over: making them is not the processing path.
	const auto samples = tilt_bench::simulated_samples(4096);
	tilt::pipeline p({}, tilt_bench::typical_calibration());
	double sink = 0.0;
	for (unsigned long long i = 0; i < n; ++i) {
		p.push(samples[i & 4095]);
		if (every && i % every == 0)
			sink += p.current_reading().pitch.value();
	}
	std::printf("%llu samples, %.3f\n", n, sink);
	return 0;
}
