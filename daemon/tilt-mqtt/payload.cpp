// SPDX-License-Identifier: MIT
#include "payload.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

#include <nlohmann/json.hpp>

namespace tilt_mqtt {

using tiltd::property;

namespace {

// To 1/scale: an integer divided by a power of ten is the double nearest the
// decimal, so it prints as that decimal.
nlohmann::ordered_json rounded(double v, double scale)
{
	if (!std::isfinite(v))
		return nullptr;
	const double r = std::round(v * scale) / scale;
	return r == 0.0 ? 0.0 : r; // no "-0"
}

} // namespace

std::string rfc3339_utc(std::uint64_t epoch_us)
{
	const auto secs = static_cast<std::time_t>(epoch_us / 1000000);
	const auto micros = static_cast<unsigned>(epoch_us % 1000000);
	std::tm tm{};
	if (!gmtime_r(&secs, &tm))
		return {};
	char buf[64];
	const int n = std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06uZ",
				    tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min,
				    tm.tm_sec, micros);
	return n > 0 && static_cast<std::size_t>(n) < sizeof buf ? std::string(buf, static_cast<std::size_t>(n))
								   : std::string();
}

std::string reading_payload(const tiltd::property_values &v, bool tiltd_present)
{
	auto d = [&](property p) { return tiltd_present ? std::get<double>(v[p]) : NAN; };
	nlohmann::ordered_json j;
	j["pitch"] = rounded(d(property::pitch), 1e4);
	j["roll"] = rounded(d(property::roll), 1e4);
	j["accuracy"] = rounded(d(property::accuracy), 1e4);
	j["temperature"] = rounded(d(property::temperature), 1e2);
	j["yaw_rate"] = rounded(d(property::yaw_rate), 1e3);
	const bool valid = tiltd_present && std::isfinite(std::get<double>(v[property::pitch]));
	j["stationary"] = valid ? nlohmann::ordered_json(std::get<bool>(v[property::stationary])) : nullptr;
	j["averaging"] = tiltd_present ? std::get<std::uint32_t>(v[property::averaging]) : 0u;
	const std::uint64_t ts = tiltd_present ? std::get<std::uint64_t>(v[property::timestamp]) : 0;
	if (ts != 0) {
		j["time"] = rfc3339_utc(ts);
		j["timestamp_us"] = ts;
	} else {
		j["time"] = nullptr;
		j["timestamp_us"] = nullptr;
	}
	if (tiltd_present) {
		j["sensor_state"] = std::get<std::string>(v[property::sensor_state]);
		j["calibration"] = std::get<std::string>(v[property::calibration_state]);
		j["sensor"] = std::get<std::string>(v[property::sensor]);
	} else {
		j["sensor_state"] = tiltd_unavailable;
		j["calibration"] = nullptr;
		j["sensor"] = nullptr;
	}
	j["units"] = {{"pitch", "deg"},
		      {"roll", "deg"},
		      {"accuracy", "deg"},
		      {"temperature", "Cel"},
		      {"yaw_rate", "deg/s"}};
	// Accuracy is a 99 % bound (README, "The live accuracy").
	j["accuracy_confidence"] = 0.99;
	// Strings from the bus are UTF-8 (D-Bus guarantees it); replace, never throw.
	return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

} // namespace tilt_mqtt
