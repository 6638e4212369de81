// SPDX-License-Identifier: MIT
#include "measure_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bus_errors.hpp"

namespace tiltd {

namespace {

std::string number(double v)
{
	char buf[48];
	std::snprintf(buf, sizeof buf, "%g", v);
	return buf;
}

// Degrees to the thousandth: the bounds asked for go down to hundredths.
std::string degrees_text(double v)
{
	char buf[48];
	std::snprintf(buf, sizeof buf, "%.3f", v);
	return buf;
}

std::string celsius_text(double v)
{
	char buf[48];
	std::snprintf(buf, sizeof buf, "%.1f", v);
	return buf;
}

std::string seconds_text(std::chrono::nanoseconds d)
{
	return number(std::chrono::duration<double>(d).count());
}

// The running mean as long as the timeout lets it grow at the sample rate.
tilt::pipeline_config session_config(tilt::pipeline_config c, double rate_hz,
				     std::chrono::nanoseconds timeout)
{
	std::size_t n = tilt::max_average_n;
	if (rate_hz > 0.0 && std::isfinite(rate_hz)) {
		const double want = std::ceil(rate_hz * std::chrono::duration<double>(timeout).count());
		n = want >= static_cast<double>(tilt::max_average_n) ? tilt::max_average_n
								      : static_cast<std::size_t>(want);
	}
	c.mode = tilt::averaging_mode::running;
	c.average_n = std::clamp<std::size_t>(n, measure_min_samples, tilt::max_average_n);
	return c;
}

} // namespace

measure_request parse_measure_request(double accuracy_deg, std::uint32_t timeout_s,
				      double motion_limit_s)
{
	if (!std::isfinite(accuracy_deg) || accuracy_deg <= 0.0 ||
	    accuracy_deg > measure_accuracy_max_deg)
		throw bus_error(error::invalid_argument,
				"accuracy_deg " + number(accuracy_deg) +
					" is not a bound in degrees: use a number > 0 and <= 90");
	if (timeout_s < 1 || timeout_s > measure_timeout_max_s)
		throw bus_error(error::invalid_argument,
				"timeout_s " + std::to_string(timeout_s) + " is out of range 1..3600");
	measure_request r;
	r.accuracy_deg = accuracy_deg;
	r.timeout = std::chrono::seconds(timeout_s);
	if (std::isfinite(motion_limit_s) && motion_limit_s > 0.0)
		r.motion_limit = std::chrono::duration_cast<std::chrono::nanoseconds>(
			std::chrono::duration<double>(motion_limit_s));
	return r;
}

measure_session::measure_session(const tilt::pipeline_config &main, const tilt::calibration &cal,
				 double sample_rate_hz, const measure_request &request,
				 std::chrono::nanoseconds now)
	: request_(request), pipeline_(session_config(main, sample_rate_hz, request.timeout), cal),
	  start_(now), deadline_(now + request.timeout), reachable_(std::nan(""))
{
}

double measure_session::reachable_now(const tilt::reading &r) const
{
	// The pipeline's own Accuracy of this mean with the noise term of the
	// longest mean it keeps: what averaging at rest can bring it down to.
	const tilt::reading longest = pipeline_.current_reading(tilt::max_average_n);
	return longest.valid ? std::min(longest.accuracy.value(), r.accuracy.value())
			     : r.accuracy.value();
}

void measure_session::fail(const char *error_name, std::string message)
{
	state_ = measure_state::failed;
	failure_error_ = error_name;
	failure_ = std::move(message);
}

measure_state measure_session::update(std::chrono::nanoseconds now)
{
	if (state_ != measure_state::running)
		return state_;
	const tilt::reading r = pipeline_.current_reading();
	reading_ = r;
	const double bound = request_.accuracy_deg;
	if (pipeline_.samples() > 0 && !r.stationary) {
		if (!moving_) {
			moving_ = true;
			moving_since_ = now;
		}
		if (now - moving_since_ >= request_.motion_limit) {
			fail(error::not_stationary, "the part kept moving for " +
							    seconds_text(now - moving_since_) +
							    " s: no reading at rest to measure");
			return state_;
		}
	} else if (r.stationary) {
		moving_ = false;
	}

	if (r.valid && r.stationary && r.averaged >= measure_min_samples) {
		rested_ = true;
		if (r.accuracy.value() <= bound) {
			state_ = measure_state::reached;
			return state_;
		}
		if (!(best_.valid && best_.accuracy.value() <= r.accuracy.value()))
			best_ = r;
		reachable_ = reachable_now(r);
		if (bound < reachable_) {
			fail(error::accuracy_unreachable,
			     "±" + degrees_text(bound) + "° is below what this part can reach here: ±" +
				     degrees_text(reachable_) + "° at best (averaging " +
				     std::to_string(tilt::max_average_n) + " samples at rest, calibration " +
				     tilt::steps_to_string(pipeline_.current_calibration().steps) + ", " +
				     celsius_text(r.temperature.value()) + " °C); ask for ±" +
				     degrees_text(reachable_) + "° or more, or calibrate the part");
			return state_;
		}
	}

	if (now < deadline_)
		return state_;
	const std::string within = " within " + seconds_text(request_.timeout) + " s";
	if (pipeline_.samples() == 0)
		fail(error::measure_timed_out, "no samples arrived" + within);
	else if (!rested_)
		fail(error::not_stationary, "the part did not stay still for " +
						    std::to_string(measure_min_samples) + " samples" + within);
	else
		fail(error::measure_timed_out,
		     "±" + degrees_text(bound) + "° not reached" + within + ": the best was ±" +
			     degrees_text(best_.accuracy.value()) + "° from " +
			     std::to_string(best_.averaged) + " samples at rest (±" +
			     degrees_text(reachable_) + "° is reachable); allow longer");
	return state_;
}

} // namespace tiltd
