// SPDX-License-Identifier: MIT
#include "publish_policy.hpp"

#include <cmath>

namespace tiltd {

namespace {

using tilt1::publish_rule;

// NaN (no reading) to a number and back is a change; NaN to NaN is not.
bool moved(double published, double now, double band)
{
	const bool pn = std::isnan(published), nn = std::isnan(now);
	if (pn || nn)
		return pn != nn;
	return std::fabs(now - published) > band;
}

} // namespace

std::uint32_t reading_properties()
{
	std::uint32_t mask = 0;
	for (const auto &p : tilt1::properties)
		if (p.rule != publish_rule::state)
			mask |= tilt1::bit(p.id);
	return mask;
}

std::uint32_t publish_policy::update(const property_values &now)
{
	std::uint32_t mask = 0;
	auto take = [&](property id) {
		published_[id] = now[id];
		mask |= tilt1::bit(id);
	};
	for (const auto &p : tilt1::properties) {
		const auto &was = published_[p.id];
		const auto &is = now[p.id];
		switch (p.rule) {
		case publish_rule::angle:
		case publish_rule::temperature:
		case publish_rule::yaw_rate: {
			const double band = p.rule == publish_rule::angle	? bands_.angle
					    : p.rule == publish_rule::temperature ? bands_.temperature
										: bands_.yaw_rate;
			if (moved(std::get<double>(was), std::get<double>(is), band))
				take(p.id);
			break;
		}
		case publish_rule::on_change:
			if (was != is)
				take(p.id);
			break;
		case publish_rule::with_reading:
		case publish_rule::state:
			break;
		}
	}
	if (mask != 0)
		for (const auto &p : tilt1::properties)
			if (p.rule == publish_rule::with_reading && published_[p.id] != now[p.id])
				take(p.id);
	return mask;
}

} // namespace tiltd
