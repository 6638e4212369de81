// SPDX-License-Identifier: MIT
#include "offline_support.hpp"

#include <charconv>
#include <cmath>

#include "commands.hpp"

namespace tiltctl {

unsigned axes_of_model(std::string_view model)
{
	if (model == "adxc1500")
		return 2;
	if (model == "adxc1501")
		return 3;
	throw usage_error("unknown model '" + std::string(model) +
			  "' (use adxc1500, 2-axis, or adxc1501, 3-axis)");
}

std::vector<double> parse_number_list(std::string_view text, std::string_view option)
{
	std::vector<double> out;
	std::size_t start = 0;
	while (start <= text.size()) {
		std::size_t end = text.find(',', start);
		if (end == std::string_view::npos)
			end = text.size();
		const auto item = text.substr(start, end - start);
		double v = 0.0;
		const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
		if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() ||
		    !std::isfinite(v))
			throw usage_error(std::string(option) + ": '" + std::string(item) +
					  "' is not a number (expected a list like 25,85,-40)");
		out.push_back(v);
		start = end + 1;
	}
	return out;
}

void require_range(std::string_view option, double v, double lo, double hi)
{
	if (!std::isfinite(v) || v < lo || v > hi)
		throw usage_error(std::string(option) + " must be within " + format_number(lo) +
				  " .. " + format_number(hi) + ", not " + format_number(v));
}

std::string metadata_value(const tilt::capture_metadata &meta, std::string_view key)
{
	for (const auto &[k, v] : meta.extra)
		if (k == key)
			return v;
	return {};
}

std::string format_number(double v)
{
	char buf[64];
	const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
	return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

} // namespace tiltctl
