// SPDX-License-Identifier: MIT
// A simulated ADXC1500/ADXC1501 as a backend: a part drawn from part_model.hpp, set
// in a scripted scenario (orientation, temperature, vibration, motion), sampled at
// exact 1/rate spacing. Deterministic from the seed: the same config gives the same
// samples, paced or not.
//
// Unpaced (default): poll_fd() = -1 and read() makes as many samples as asked, for
// offline use (benchmarks, `tiltctl simulate`). Paced: poll_fd() is a timerfd that
// ticks every `tick`; read() emits the samples real time has produced since start.
//
// Orientation convention: a part at pitch θ (about its y axis) and roll φ (about
// its x axis) measures gravity's reaction (sin θ, cos θ·sin φ, cos θ·cos φ) g, so
// flat reads +1 g on z, and pitch = atan2(x, √(y²+z²)), roll = atan2(y, z).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "tilt/backend.hpp"
#include "tilt/part_model.hpp"

namespace tilt {

struct orientation {
	degrees pitch{};
	degrees roll{};
};

[[nodiscard]] std::array<g_force, 3> gravity_in_sensor_frame(orientation o);

// A sinusoidal acceleration added to gravity: amplitude per sensor axis.
struct vibration {
	std::array<g_force, 3> amplitude{};
	double frequency_hz = 0.0;
};

// The vehicle moving: a yaw rate and a steady acceleration (sensor frame).
struct motion {
	deg_per_s yaw_rate{};
	std::array<g_force, 3> accel{};
};

// One timed piece of a scenario. The orientation moves linearly from where the
// previous segment ended (or dummy_config::start) to `target` over `duration`; a
// hold has target equal to that. Vibration and motion apply during the segment.
struct scenario_segment {
	std::chrono::nanoseconds duration{};
	orientation target{};
	vibration vib{};
	motion mot{};

	[[nodiscard]] static scenario_segment hold(std::chrono::nanoseconds d, orientation at)
	{
		return {d, at, {}, {}};
	}
	[[nodiscard]] static scenario_segment ramp(std::chrono::nanoseconds d, orientation to)
	{
		return {d, to, {}, {}};
	}
};

// Sum of the segments' durations.
[[nodiscard]] std::chrono::nanoseconds scenario_length(const std::vector<scenario_segment> &s);

// A short tilt scenario for demos: level, ramp to 5° pitch, hold, a drive-off with
// yaw and acceleration, roll to -3°, back to level. About 12 s.
[[nodiscard]] std::vector<scenario_segment> demo_scenario();

struct dummy_config {
	unsigned accel_axes = 3; // 2: ADXC1500, 3: ADXC1501
	std::uint64_t seed = 1;
	error_model errors{};
	// The noise sequence's own seed; unset, it is derived from `seed`, so one part
	// always has the same noise. Set it to capture one part several times with
	// independent noise, as a real part gives.
	std::optional<std::uint64_t> noise_seed;
	// A given part (e.g. make_corner_part()) instead of the one drawn from `seed`
	// and `errors`; its own accel_axes then applies.
	std::optional<part> custom_part;
	// Operating time of the part at the first sample: its drift ages with it.
	std::chrono::nanoseconds age{};
	double sample_rate_hz = 1000.0;

	orientation start{};
	// A fixed gravity vector in the sensor frame (g) instead of orientations, e.g.
	// {1, 0, 0} for the +x position of a flip; overrides start and the segments'.
	std::optional<std::array<g_force, 3>> gravity;

	// Die temperature: start value plus a ramp, held within -40…105 °C.
	celsius temperature{25.0};
	double temperature_ramp_c_per_min = 0.0;

	vibration vib{}; // always present (engine), added to the segments' own
	// After the last segment its final orientation is held, without its vibration
	// or motion.
	std::vector<scenario_segment> scenario;

	// end_of_data once the simulated time reaches this (samples with time < duration).
	std::optional<std::chrono::nanoseconds> duration;

	bool paced = false;
	std::chrono::nanoseconds tick{std::chrono::milliseconds(10)};

	// Simulated device loss: read() returns device_lost once the simulated time
	// reaches device_loss_at; reconnect() succeeds once reconnect_after of real time
	// has passed. Paced, the samples of the outage are lost, like a real device's.
	std::optional<std::chrono::nanoseconds> device_loss_at;
	std::chrono::nanoseconds reconnect_after{std::chrono::milliseconds(100)};
};

class dummy_backend final : public backend {
public:
	// Throws backend_error for a config that makes no sense (rate <= 0, tick <= 0,
	// accel_axes not 2/3) or when the timerfd cannot be created.
	explicit dummy_backend(dummy_config cfg = {});
	~dummy_backend() override;

	[[nodiscard]] const sensor_info &info() const override { return info_; }
	[[nodiscard]] int poll_fd() const override { return timer_fd_; }
	read_status read(const sample_sink &sink, std::size_t max_samples) override;
	bool reconnect() override;

	// Ground truth, for tests and benchmarks.
	[[nodiscard]] const part &simulated_part() const { return part_; }
	[[nodiscard]] const dummy_config &config() const { return cfg_; }
	[[nodiscard]] orientation orientation_at(std::chrono::nanoseconds t) const;
	[[nodiscard]] std::array<g_force, 3> true_accel_at(std::chrono::nanoseconds t) const;
	[[nodiscard]] deg_per_s true_yaw_rate_at(std::chrono::nanoseconds t) const;
	[[nodiscard]] celsius temperature_at(std::chrono::nanoseconds t) const;
	[[nodiscard]] std::uint64_t samples_emitted() const { return next_index_; }

	// Steering at run time, what a hand turning the part or a chamber's new
	// setpoint does (tiltd's SIGUSR1/SIGUSR2). Both take effect at the simulated
	// present: the next sample not yet due (paced) or not yet read (unpaced), so
	// samples already made are never changed and a run stays deterministic for a
	// given sequence of calls.
	//
	// The rest of the scenario is replaced by `seg`, which starts from the
	// orientation the part has now; its target is held afterwards. A fixed
	// `gravity` of the config ends here (the ramp starts from `start`).
	void steer(const scenario_segment &seg);
	// The die temperature moves linearly from its present value to `to` over
	// `ramp`, then holds; the configured temperature ramp ends here.
	void steer_temperature(celsius to, std::chrono::nanoseconds ramp);
	// The simulated present, as defined above.
	[[nodiscard]] std::chrono::nanoseconds present() const;

private:
	[[nodiscard]] std::chrono::nanoseconds time_of(std::uint64_t index) const;
	[[nodiscard]] std::uint64_t index_at(std::chrono::nanoseconds t) const;
	[[nodiscard]] std::uint64_t realtime_index() const;
	[[nodiscard]] const scenario_segment *segment_at(std::chrono::nanoseconds t,
							 orientation &from, double &frac) const;
	void drain_timer() const;
	void add_dynamics(std::array<g_force, 3> &a, const scenario_segment *seg,
			  std::chrono::nanoseconds t) const;

	dummy_config cfg_;
	part part_;
	noise_generator rng_;
	sensor_info info_;
	std::vector<std::chrono::nanoseconds> segment_end_; // cumulative
	double period_ns_;
	std::uint64_t next_index_ = 0;
	std::optional<std::uint64_t> end_index_;
	std::optional<std::uint64_t> loss_index_;
	bool lost_ = false;
	std::chrono::steady_clock::time_point lost_since_{};
	int timer_fd_ = -1;
	std::chrono::steady_clock::time_point start_{};
	// Hot-path caches (see read()).
	std::array<g_force, 3> gravity_{};
	orientation gravity_for_{};
	bool gravity_cached_ = false;
	std::array<g_force, 3> offsets_{};
	celsius offsets_temperature_{};
	std::chrono::nanoseconds offsets_time_{};
	bool offsets_cached_ = false;
	// steer_temperature() calls in time order; empty: the configured ramp.
	struct temperature_step {
		std::chrono::nanoseconds at{};
		std::chrono::nanoseconds ramp{};
		double from = 0.0;
		double to = 0.0;
	};
	std::vector<temperature_step> temperature_steps_;
};

} // namespace tilt
