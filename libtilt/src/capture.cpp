// SPDX-License-Identifier: MIT
#include "tilt/capture.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

#include "tilt/error.hpp"
#include "tilt/message_text.hpp"

namespace tilt {

std::array<g_force, 3> position::expected() const
{
	using k = kind;
	switch (where) {
	case k::level:
	case k::z_up:
		return {g_force(0), g_force(0), g_force(1)};
	case k::z_down:
		return {g_force(0), g_force(0), g_force(-1)};
	case k::x_up:
		return {g_force(1), g_force(0), g_force(0)};
	case k::x_down:
		return {g_force(-1), g_force(0), g_force(0)};
	case k::y_up:
		return {g_force(0), g_force(1), g_force(0)};
	case k::y_down:
		return {g_force(0), g_force(-1), g_force(0)};
	case k::angle:
	case k::roll:
		break;
	}
	const double t = to_rad(angle).value();
	if (where == k::roll)
		return {g_force(0), g_force(std::sin(t)), g_force(std::cos(t))};
	return {g_force(std::sin(t)), g_force(0), g_force(std::cos(t))};
}

namespace {
struct named_position {
	const char *name;
	position::kind where;
};
constexpr named_position names[] = {
	{"level", position::kind::level}, {"+x", position::kind::x_up},
	{"-x", position::kind::x_down},   {"+y", position::kind::y_up},
	{"-y", position::kind::y_down},   {"+z", position::kind::z_up},
	{"-z", position::kind::z_down},
};
} // namespace

position parse_position(std::string_view text)
{
	for (const auto &n : names)
		if (text == n.name)
			return {n.where, degrees(0)};
	constexpr struct {
		std::string_view prefix;
		position::kind where;
	} tilts[] = {{"angle:", position::kind::angle},
		     {"pitch:", position::kind::angle},
		     {"roll:", position::kind::roll}};
	for (const auto &form : tilts) {
		if (!text.starts_with(form.prefix))
			continue;
		const auto num = text.substr(form.prefix.size());
		double v = 0.0;
		const auto [end, ec] = std::from_chars(num.data(), num.data() + num.size(), v);
		if (ec == std::errc() && end == num.data() + num.size() && !num.empty() &&
		    v >= -90.0 && v <= 90.0)
			return {form.where, degrees(v)};
	}
	throw calibration_error("unknown position " + tilt::quoted_text(text) +
				" (use level, +x, -x, +y, -y, +z, -z, angle:DEG (or pitch:DEG) "
				"or roll:DEG with DEG in -90..90)");
}

std::string to_string(const position &p)
{
	for (const auto &n : names)
		if (p.where == n.where && !p.tilted())
			return n.name;
	char buf[64];
	const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, p.angle.value());
	return (p.where == position::kind::roll ? "roll:" : "angle:") +
	       std::string(buf, ec == std::errc() ? end : buf);
}

orientation_capture::orientation_capture(position where, const capture_config &cfg)
	: where_(where), cfg_(cfg), detector_(cfg.stationarity),
	  acc_(cfg.samples ? cfg.samples : 1)
{
	cfg_.samples = acc_.size();
}

orientation_capture::orientation_capture(position where, std::size_t n_samples,
					 const stationarity_config &stationarity,
					 std::chrono::nanoseconds motion_timeout)
	: orientation_capture(where, capture_config{n_samples, stationarity, motion_timeout})
{
}

capture_progress orientation_capture::push(const sample &s)
{
	if (state_ != capture_state::running)
		return progress();
	if (!in_physical_range(s, cfg_.range)) {
		++rejected_;
		return progress();
	}
	axes_ = s.accel_axes;
	const bool still = detector_.push(s);
	if (!still) {
		if (!moving_) {
			// The samples collected so far may already hold the start of the
			// motion that the detector saw only now: all of them go.
			moving_ = true;
			motion_since_ = s.time;
			if (acc_.filling() > 0)
				++restarts_;
			acc_.reset();
		} else if (s.time - motion_since_ > cfg_.motion_timeout) {
			state_ = capture_state::failed;
			failure_ = "capture at " + to_string(where_) + " failed: the part kept moving for " +
				   std::to_string(std::chrono::duration_cast<std::chrono::seconds>(
							  cfg_.motion_timeout).count()) +
				   " s; hold it still in position";
		}
		return progress();
	}
	moving_ = false;
	if (acc_.push({s.accel[0].value(), s.accel[1].value(), s.accel[2].value(),
		       s.temperature.value()}))
		state_ = capture_state::done;
	return progress();
}

capture_progress orientation_capture::progress() const
{
	return {state_, state_ == capture_state::done ? cfg_.samples : acc_.filling(), cfg_.samples,
		restarts_, rejected_};
}

capture_result orientation_capture::result() const
{
	if (state_ != capture_state::done)
		throw calibration_error("capture at " + to_string(where_) + " is not complete" +
					(failure_.empty() ? std::string() : ": " + failure_));
	capture_result r;
	r.where = where_;
	r.accel_axes = axes_;
	const auto &m = acc_.block();
	for (std::size_t i = 0; i < 3; ++i) {
		r.mean[i] = g_force(i < axes_ ? m[i] : 0.0);
		r.noise_rms[i] = i < axes_ ? to_mg(g_force(acc_.noise(i).sample_rms)) : milli_g(0.0);
	}
	r.temperature = celsius(m[3]);
	r.samples = cfg_.samples;
	r.restarts = restarts_;
	r.rejected = rejected_;
	return r;
}

} // namespace tilt
