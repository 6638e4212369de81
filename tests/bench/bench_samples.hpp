// SPDX-License-Identifier: MIT
// Inputs of the performance benchmarks: samples of a simulated part and a
// calibration with every term a real one has (temperature polynomials, cross-axis,
// linearity), so no fast path is taken that production would not take.
#pragma once

#include <cstddef>
#include <vector>

#include "tilt/calibration.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/sample.hpp"

namespace tilt_bench {

// n samples of a part at 3° pitch with a slow temperature ramp (so the cached
// temperature coefficients are re-evaluated as in a warming vehicle).
inline std::vector<tilt::sample> simulated_samples(std::size_t n)
{
	tilt::dummy_config cfg;
	cfg.seed = 7;
	cfg.start = {tilt::degrees(3.0), tilt::degrees(-1.0)};
	cfg.temperature_ramp_c_per_min = 6.0;
	tilt::dummy_backend sim(cfg);
	std::vector<tilt::sample> out;
	out.reserve(n);
	sim.read([&out](const tilt::sample &s) { out.push_back(s); }, n);
	return out;
}

inline tilt::calibration typical_calibration()
{
	tilt::calibration cal;
	cal.model = "adxc1501";
	cal.accel_axes = 3;
	cal.steps = tilt::step_six_position | tilt::step_temp_offset | tilt::step_temp_gain |
		    tilt::step_linearity;
	cal.temperature_points = {tilt::celsius(-40.0), tilt::celsius(25.0), tilt::celsius(85.0)};
	for (auto &ax : cal.axis) {
		ax.offset = {-2e-6, 1e-4, 0.004};
		ax.gain = {1e-9, -2e-7, 1.01};
		ax.k2 = 1e-4;
		ax.k3 = -4e-3;
	}
	cal.cross_axis = {{{1.0, 0.001, -0.0005}, {0.0007, 1.0, 0.0003}, {-0.0002, 0.0004, 1.0}}};
	cal.residual_rms = tilt::milli_g(0.2);
	return cal;
}

} // namespace tilt_bench
