// SPDX-License-Identifier: MIT
#include "tilt/dummy_backend.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include <sys/timerfd.h>
#include <unistd.h>

#include "tilt/error.hpp"

namespace tilt {

using namespace std::chrono_literals;

std::array<g_force, 3> gravity_in_sensor_frame(orientation o)
{
	const double th = to_rad(o.pitch).value();
	const double ph = to_rad(o.roll).value();
	return {g_force(std::sin(th)), g_force(std::cos(th) * std::sin(ph)),
		g_force(std::cos(th) * std::cos(ph))};
}

std::chrono::nanoseconds scenario_length(const std::vector<scenario_segment> &s)
{
	std::chrono::nanoseconds total{};
	for (const auto &seg : s)
		total += seg.duration;
	return total;
}

std::vector<scenario_segment> demo_scenario()
{
	const orientation level{};
	const orientation uphill{degrees(5.0), degrees(0.0)};
	const orientation side{degrees(0.0), degrees(-3.0)};
	scenario_segment drive = scenario_segment::hold(2s, level);
	drive.mot.yaw_rate = deg_per_s(8.0);
	drive.mot.accel = {g_force(0.15), g_force(0.05), g_force(0.0)};
	drive.vib = {{g_force(0.02), g_force(0.02), g_force(0.05)}, 30.0};
	return {
		scenario_segment::hold(2s, level),
		scenario_segment::ramp(1s, uphill),
		scenario_segment::hold(2s, uphill),
		scenario_segment::ramp(1s, level),
		drive,
		scenario_segment::ramp(1s, side),
		scenario_segment::hold(2s, side),
		scenario_segment::ramp(1s, level),
	};
}

dummy_backend::dummy_backend(dummy_config cfg)
	: cfg_(std::move(cfg)),
	  part_(cfg_.custom_part ? *cfg_.custom_part
				 : draw_part(cfg_.errors, cfg_.seed, cfg_.accel_axes)),
	  // A stream of its own, so the noise does not shift when the draw changes.
	  rng_(cfg_.noise_seed ? *cfg_.noise_seed : cfg_.seed ^ 0x6a09e667f3bcc909ull),
	  period_ns_(0.0)
{
	if (cfg_.custom_part)
		cfg_.accel_axes = part_.accel_axes;
	if (!(cfg_.sample_rate_hz > 0.0) || !std::isfinite(cfg_.sample_rate_hz))
		throw backend_error("simulated sensor: sample rate must be > 0 Hz");
	if (cfg_.accel_axes != 2 && cfg_.accel_axes != 3)
		throw backend_error("simulated sensor: accel_axes must be 2 (adxc1500) or 3 (adxc1501)");
	if (cfg_.paced && cfg_.tick <= 0ns)
		throw backend_error("simulated sensor: tick must be > 0");
	period_ns_ = 1e9 / cfg_.sample_rate_hz;
	part_.set_sample_rate(cfg_.sample_rate_hz);

	std::chrono::nanoseconds end{};
	segment_end_.reserve(cfg_.scenario.size());
	for (const auto &seg : cfg_.scenario) {
		if (seg.duration < 0ns)
			throw backend_error("simulated sensor: a scenario segment has a negative duration");
		end += seg.duration;
		segment_end_.push_back(end);
	}
	if (cfg_.duration)
		end_index_ = index_at(*cfg_.duration);
	if (cfg_.device_loss_at)
		loss_index_ = index_at(*cfg_.device_loss_at);

	info_.model = part_.model;
	info_.serial = part_.serial;
	info_.description = "simulated " + part_.model + " (seed " + std::to_string(cfg_.seed) + ")";
	info_.accel_axes = part_.accel_axes;
	info_.has_gyro = true;
	info_.has_temperature = true;
	info_.sample_rate_hz = cfg_.sample_rate_hz;

	if (cfg_.paced) {
		timer_fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
		if (timer_fd_ < 0)
			throw backend_error(std::string("simulated sensor: timerfd_create: ") +
					    std::strerror(errno));
		const auto secs = std::chrono::duration_cast<std::chrono::seconds>(cfg_.tick);
		itimerspec its{};
		its.it_interval.tv_sec = static_cast<time_t>(secs.count());
		its.it_interval.tv_nsec = static_cast<long>((cfg_.tick - secs).count());
		its.it_value = its.it_interval;
		if (::timerfd_settime(timer_fd_, 0, &its, nullptr) < 0) {
			const int e = errno;
			::close(timer_fd_);
			throw backend_error(std::string("simulated sensor: timerfd_settime: ") +
					    std::strerror(e));
		}
		start_ = std::chrono::steady_clock::now();
	}
}

dummy_backend::~dummy_backend()
{
	if (timer_fd_ >= 0)
		::close(timer_fd_);
}

std::chrono::nanoseconds dummy_backend::time_of(std::uint64_t index) const
{
	// From the index, not by accumulation: exact spacing, no drift over hours.
	return std::chrono::nanoseconds(std::llround(static_cast<double>(index) * period_ns_));
}

std::uint64_t dummy_backend::index_at(std::chrono::nanoseconds t) const
{
	// The number of samples whose time is before t.
	if (t <= 0ns)
		return 0;
	return static_cast<std::uint64_t>(std::ceil(static_cast<double>(t.count()) / period_ns_ - 1e-9));
}

std::uint64_t dummy_backend::realtime_index() const
{
	const auto elapsed = std::chrono::steady_clock::now() - start_;
	return static_cast<std::uint64_t>(
		       std::floor(static_cast<double>(
					  std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed).count()) /
				  period_ns_)) +
	       1;
}

const scenario_segment *dummy_backend::segment_at(std::chrono::nanoseconds t, orientation &from,
						  double &frac) const
{
	const auto it = std::upper_bound(segment_end_.begin(), segment_end_.end(), t);
	const auto k = static_cast<std::size_t>(it - segment_end_.begin());
	from = k == 0 ? cfg_.start : cfg_.scenario[k - 1].target;
	if (k == segment_end_.size()) {
		frac = 1.0;
		return nullptr;
	}
	const auto &seg = cfg_.scenario[k];
	const auto seg_start = segment_end_[k] - seg.duration;
	frac = seg.duration > 0ns ? static_cast<double>((t - seg_start).count()) /
					    static_cast<double>(seg.duration.count())
				  : 1.0;
	return &seg;
}

namespace {
orientation between(orientation from, const scenario_segment *seg, double frac)
{
	if (!seg)
		return from;
	return {from.pitch + (seg->target.pitch - from.pitch) * frac,
		from.roll + (seg->target.roll - from.roll) * frac};
}
} // namespace

orientation dummy_backend::orientation_at(std::chrono::nanoseconds t) const
{
	orientation from;
	double frac = 0.0;
	const auto *seg = segment_at(t, from, frac);
	return between(from, seg, frac);
}

void dummy_backend::add_dynamics(std::array<g_force, 3> &a, const scenario_segment *seg,
				 std::chrono::nanoseconds t) const
{
	const double ts = static_cast<double>(t.count()) * 1e-9;
	const double two_pi = 2.0 * std::numbers::pi;
	auto shake = [&](const vibration &v) {
		if (v.amplitude == std::array<g_force, 3>{})
			return; // most of the time: spare the sine
		const double phase = std::sin(two_pi * v.frequency_hz * ts);
		for (std::size_t i = 0; i < 3; ++i)
			a[i] += v.amplitude[i] * phase;
	};
	shake(cfg_.vib);
	if (seg) {
		shake(seg->vib);
		for (std::size_t i = 0; i < 3; ++i)
			a[i] += seg->mot.accel[i];
	}
}

std::array<g_force, 3> dummy_backend::true_accel_at(std::chrono::nanoseconds t) const
{
	orientation from;
	double frac = 0.0;
	const auto *seg = segment_at(t, from, frac);
	std::array<g_force, 3> a =
		cfg_.gravity ? *cfg_.gravity : gravity_in_sensor_frame(between(from, seg, frac));
	add_dynamics(a, seg, t);
	return a;
}

deg_per_s dummy_backend::true_yaw_rate_at(std::chrono::nanoseconds t) const
{
	orientation from;
	double frac = 0.0;
	const auto *seg = segment_at(t, from, frac);
	return seg ? seg->mot.yaw_rate : deg_per_s(0.0);
}

celsius dummy_backend::temperature_at(std::chrono::nanoseconds t) const
{
	double c = 0.0;
	const auto step = std::upper_bound(
		temperature_steps_.begin(), temperature_steps_.end(), t,
		[](std::chrono::nanoseconds x, const temperature_step &s) { return x < s.at; });
	if (step == temperature_steps_.begin()) {
		const double minutes = static_cast<double>(t.count()) / 60e9;
		c = cfg_.temperature.value() + cfg_.temperature_ramp_c_per_min * minutes;
	} else {
		const auto &s = *(step - 1);
		const double frac = s.ramp > 0ns ? std::min(1.0, static_cast<double>((t - s.at).count()) /
									 static_cast<double>(s.ramp.count()))
						 : 1.0;
		c = s.from + (s.to - s.from) * frac;
	}
	return celsius(std::clamp(c, error_model::t_min.value(), error_model::t_max.value()));
}

std::chrono::nanoseconds dummy_backend::present() const
{
	// Paced, the samples real time has already produced belong to the past even
	// when nobody has read them yet.
	return time_of(cfg_.paced ? std::max(next_index_, realtime_index()) : next_index_);
}

void dummy_backend::steer(const scenario_segment &seg)
{
	if (seg.duration < 0ns)
		throw backend_error("simulated sensor: a steering segment has a negative duration");
	const auto t = present();
	const orientation here = orientation_at(t);
	const auto it = std::upper_bound(segment_end_.begin(), segment_end_.end(), t);
	const auto k = static_cast<std::size_t>(it - segment_end_.begin());
	if (k < cfg_.scenario.size()) {
		// Cut the running segment at the present: a linear ramp cut short at
		// `here` follows the same path up to it.
		auto &cut = cfg_.scenario[k];
		cut.duration = t - (segment_end_[k] - cut.duration);
		cut.target = here;
		cfg_.scenario.resize(k + 1);
	} else {
		const auto end = segment_end_.empty() ? 0ns : segment_end_.back();
		if (t > end)
			cfg_.scenario.push_back(scenario_segment::hold(t - end, here));
	}
	cfg_.scenario.push_back(seg);
	cfg_.gravity.reset();
	segment_end_.clear();
	std::chrono::nanoseconds end{};
	for (const auto &s : cfg_.scenario) {
		end += s.duration;
		segment_end_.push_back(end);
	}
}

void dummy_backend::steer_temperature(celsius to, std::chrono::nanoseconds ramp)
{
	if (ramp < 0ns)
		throw backend_error("simulated sensor: a temperature ramp has a negative duration");
	const auto t = present();
	temperature_steps_.push_back({t, ramp, temperature_at(t).value(), to.value()});
}

void dummy_backend::drain_timer() const
{
	// Only to clear POLLIN: the sample count comes from the clock, so missed or
	// coalesced expirations lose nothing.
	std::uint64_t expirations = 0;
	while (::read(timer_fd_, &expirations, sizeof(expirations)) < 0 && errno == EINTR) {
	}
}

read_status dummy_backend::read(const sample_sink &sink, std::size_t max_samples)
{
	if (timer_fd_ >= 0)
		drain_timer();
	if (lost_)
		return read_status::device_lost;

	std::uint64_t limit = next_index_ + max_samples;
	if (cfg_.paced)
		limit = std::min(limit, realtime_index());
	if (end_index_)
		limit = std::min(limit, *end_index_);
	if (loss_index_)
		limit = std::min(limit, *loss_index_);

	for (; next_index_ < limit; ++next_index_) {
		const auto t = time_of(next_index_);
		orientation from;
		double frac = 0.0;
		const auto *seg = segment_at(t, from, frac);
		std::array<g_force, 3> a;
		if (cfg_.gravity) {
			a = *cfg_.gravity;
		} else {
			// Held orientations are the common case: their trigonometry once.
			const orientation o = between(from, seg, frac);
			if (!gravity_cached_ || o.pitch != gravity_for_.pitch || o.roll != gravity_for_.roll) {
				gravity_ = gravity_in_sensor_frame(o);
				gravity_for_ = o;
				gravity_cached_ = true;
			}
			a = gravity_;
		}
		add_dynamics(a, seg, t);

		// The offsets move with temperature and age only: recomputing them after
		// 0.01 °C or 1 s changes them by < 0.001 mg, a sixtieth of an LSB.
		const celsius temp = temperature_at(t);
		if (!offsets_cached_ || std::abs((temp - offsets_temperature_).value()) >= 0.01 ||
		    t - offsets_time_ >= 1s) {
			for (std::size_t i = 0; i < 3; ++i)
				offsets_[i] = part_.offset(i, temp, cfg_.age + t);
			offsets_temperature_ = temp;
			offsets_time_ = t;
			offsets_cached_ = true;
		}
		sink(part_.measure(a, offsets_, temp, t, rng_, seg ? seg->mot.yaw_rate : deg_per_s(0.0)));
	}

	if (loss_index_ && next_index_ >= *loss_index_) {
		lost_ = true;
		loss_index_.reset();
		lost_since_ = std::chrono::steady_clock::now();
		return read_status::device_lost;
	}
	if (end_index_ && next_index_ >= *end_index_)
		return read_status::end_of_data;
	return read_status::ok;
}

bool dummy_backend::reconnect()
{
	if (!lost_)
		return true;
	if (std::chrono::steady_clock::now() - lost_since_ < cfg_.reconnect_after)
		return false;
	lost_ = false;
	// A real part keeps sampling while unreachable: those samples are gone.
	if (cfg_.paced)
		next_index_ = std::max(next_index_, realtime_index());
	return true;
}

} // namespace tilt
