// SPDX-License-Identifier: MIT
// The backend the settings name. The dummy's scenario spec (--dummy-scenario,
// [sensor] dummy_scenario) is a comma-separated list of key=value:
//   demo                  the library's demo scenario (ramps, drive-off, roll)
//   pitch=DEG, roll=DEG   a fixed orientation (default level)
//   gravity=X:Y:Z         a fixed gravity vector in g (sensor frame), e.g. 1:0:0 for +x
//   temp=C, ramp=C_PER_MIN die temperature and its ramp
//   vibration=G@HZ        sinusoidal vibration on every axis
//   axes=2|3              ADXC1500 (2) or ADXC1501 (3, default)
//   loss=S                the device is lost after S seconds (reconnects 100 ms later)
//   duration=S            end of data after S seconds
//   steps=P1/P2/...       positions (level, ±x, ±y, ±z, angle:DEG) to turn the part
//                         through: it starts at P1, SIGUSR1 turns it to the next one
//                         (a 400 ms turn with some shake, then still; cyclic)
//   temps=C1/C2/...       die temperatures: it starts at C1, SIGUSR2 moves it to the
//                         next one over 1.5 s (cyclic)
// steps excludes pitch, roll, gravity and demo; temps excludes temp and ramp.
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "dummy_scenario.hpp"
#include "dummy_steering.hpp"
#include "manager.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/error.hpp"
#include "tilt/iio_backend.hpp"
#include "tilt/message_text.hpp"
#include "tilt/replay_backend.hpp"

namespace tiltd {

namespace {

// A finite number within lo..hi: "nan", "inf" and 1e999 are no pose or time.
double number(const std::string &key, const std::string &v, double lo, double hi)
{
	char *end = nullptr;
	const double d = std::strtod(v.c_str(), &end);
	if (v.empty() || *end != '\0' || !std::isfinite(d))
		throw tilt::backend_error("dummy scenario: " + key + "=" + tilt::escaped_text(v) +
					  " is not a number");
	if (d < lo || d > hi) {
		std::ostringstream range;
		range << lo << ".." << hi;
		throw tilt::backend_error("dummy scenario: " + key + "=" + tilt::escaped_text(v) +
					  " is outside " + range.str());
	}
	return d;
}

// Seconds of sample time, more than 0 and at most a year (nanoseconds overflow
// near 292 years).
std::chrono::nanoseconds seconds(const std::string &key, const std::string &v)
{
	const double s = number(key, v, 0.0, 365.0 * 24 * 3600);
	if (s <= 0.0)
		throw tilt::backend_error("dummy scenario: " + key + "=" + tilt::escaped_text(v) +
					  " must be more than 0 s");
	return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// The die temperatures the simulated part is specified for.
constexpr double temp_lo = -40.0;
constexpr double temp_hi = 105.0;

// A/B/C, each parsed by `one`.
template <class F>
void each_step(const std::string &key, const std::string &value, F &&one)
{
	std::istringstream in(value);
	std::string v;
	std::size_t n = 0;
	while (std::getline(in, v, '/')) {
		if (v.empty())
			throw tilt::backend_error("dummy scenario: " + key + "=" +
						  tilt::escaped_text(value) + " has an empty step");
		one(v);
		++n;
	}
	if (n == 0)
		throw tilt::backend_error("dummy scenario: " + key + "= needs at least one step, e.g. " +
					  key + (key == "steps" ? "=level/+x/-x" : "=25/85/-40"));
}

tilt::dummy_config parse_spec(const std::string &spec, unsigned long seed, double rate,
			      dummy_steps &steps)
{
	tilt::dummy_config c;
	bool fixed_orientation = false;
	bool fixed_temperature = false;
	c.seed = seed;
	c.paced = true;
	// One wakeup per published reading at the default 10 Hz: tiltd's cost is per
	// wakeup (about 0.01 % of a core each here), hardly per sample.
	c.tick = std::chrono::milliseconds(100);
	if (rate > 0.0)
		c.sample_rate_hz = rate;
	std::istringstream in(spec);
	std::string item;
	while (std::getline(in, item, ',')) {
		while (!item.empty() && item.front() == ' ')
			item.erase(item.begin());
		if (item.empty())
			continue;
		const auto eq = item.find('=');
		const std::string key = item.substr(0, eq);
		const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
		if (key == "demo" && eq == std::string::npos) {
			c.scenario = tilt::demo_scenario();
			fixed_orientation = true;
		} else if (key == "pitch") {
			c.start.pitch = tilt::degrees(number(key, value, -90.0, 90.0));
			fixed_orientation = true;
		} else if (key == "roll") {
			c.start.roll = tilt::degrees(number(key, value, -180.0, 180.0));
			fixed_orientation = true;
		} else if (key == "steps") {
			steps.positions.clear();
			each_step(key, value, [&](const std::string &v) {
				try {
					steps.positions.push_back(tilt::parse_position(v));
				} catch (const tilt::error &e) {
					throw tilt::backend_error("dummy scenario: steps=" +
								  tilt::escaped_text(value) + ": " + e.what());
				}
			});
		} else if (key == "temps") {
			steps.temperatures.clear();
			each_step(key, value, [&](const std::string &v) {
				steps.temperatures.emplace_back(number(key, v, temp_lo, temp_hi));
			});
		} else if (key == "gravity") {
			fixed_orientation = true;
			std::array<tilt::g_force, 3> g{};
			std::istringstream gs(value);
			std::string part;
			std::size_t i = 0;
			while (std::getline(gs, part, ':')) {
				if (i == 3)
					throw tilt::backend_error("dummy scenario: gravity needs X:Y:Z");
				g[i++] = tilt::g_force(number(key, part, -2.0, 2.0));
			}
			if (i != 3)
				throw tilt::backend_error("dummy scenario: gravity needs X:Y:Z");
			c.gravity = g;
		} else if (key == "temp") {
			c.temperature = tilt::celsius(number(key, value, temp_lo, temp_hi));
			fixed_temperature = true;
		} else if (key == "ramp") {
			c.temperature_ramp_c_per_min = number(key, value, -100.0, 100.0);
			fixed_temperature = true;
		} else if (key == "vibration") {
			const auto at = value.find('@');
			if (at == std::string::npos)
				throw tilt::backend_error("dummy scenario: vibration needs G@HZ");
			const double a = number(key, value.substr(0, at), 0.0, 2.0);
			c.vib.amplitude = {tilt::g_force(a), tilt::g_force(a), tilt::g_force(a)};
			c.vib.frequency_hz = number(key, value.substr(at + 1), 0.0, 50000.0);
		} else if (key == "axes") {
			if (value != "2" && value != "3")
				throw tilt::backend_error("dummy scenario: axes=" + tilt::escaped_text(value) +
							  ": axes must be 2 or 3");
			c.accel_axes = value == "2" ? 2 : 3;
		} else if (key == "loss") {
			c.device_loss_at = seconds(key, value);
		} else if (key == "duration") {
			c.duration = seconds(key, value);
		} else {
			throw tilt::backend_error("dummy scenario: unknown item " + tilt::quoted_text(item) +
						  " (known: demo, pitch, roll, gravity, temp, ramp, "
						  "vibration, axes, loss, duration, steps, temps)");
		}
	}
	if (!steps.positions.empty()) {
		if (fixed_orientation)
			throw tilt::backend_error("dummy scenario: steps= sets the orientation; drop "
						  "pitch, roll, gravity and demo");
		c.start = orientation_of(steps.positions.front());
	}
	if (!steps.temperatures.empty()) {
		if (fixed_temperature)
			throw tilt::backend_error("dummy scenario: temps= sets the temperature; drop "
						  "temp and ramp");
		c.temperature = steps.temperatures.front();
	}
	return c;
}

} // namespace

tilt::dummy_config parse_dummy_scenario(const std::string &spec, unsigned long seed, double rate)
{
	dummy_steps steps;
	return parse_spec(spec, seed, rate, steps);
}

dummy_steps parse_dummy_steps(const std::string &spec)
{
	dummy_steps steps;
	(void)parse_spec(spec, 1, 0.0, steps);
	return steps;
}

std::unique_ptr<tilt::backend> make_backend(const settings &s)
{
	switch (s.backend) {
	case backend_kind::iio: {
		tilt::iio_options o;
		o.uri = s.uri;
		o.device = s.device;
		o.sample_rate_hz = s.sample_rate;
		return std::make_unique<tilt::iio_backend>(o);
	}
	case backend_kind::dummy:
		return std::make_unique<tilt::dummy_backend>(
			parse_dummy_scenario(s.dummy_scenario, s.dummy_seed, s.sample_rate));
	case backend_kind::replay:
		if (s.replay_file.empty())
			throw tilt::backend_error("the replay backend needs a file (--replay-file, "
						  "[sensor] replay_file)");
		return std::make_unique<tilt::replay_backend>(s.replay_file);
	}
	throw tilt::backend_error("unknown backend");
}

} // namespace tiltd
