// SPDX-License-Identifier: MIT
#include "offline_support.hpp"

#include <charconv>
#include <cmath>

#include "commands.hpp"
#include "tilt/message_text.hpp"

namespace tiltctl {

unsigned axes_of_model(std::string_view model)
{
	if (model == "adxc1500")
		return 2;
	if (model == "adxc1501")
		return 3;
	throw usage_error("unknown model " + tilt::quoted_text(model) +
			  " (use adxc1500, 2-axis, or adxc1501, 3-axis)");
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
			throw usage_error(std::string(option) + ": " + tilt::quoted_text(item) +
					  " is not a number (expected a list like 25,85,-40)");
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

std::optional<double> metadata_number(const tilt::capture_metadata &meta, std::string_view key)
{
	const std::string v = metadata_value(meta, key);
	if (v.empty())
		return std::nullopt;
	try {
		const auto list = parse_number_list(v, key);
		if (list.size() == 1)
			return list.front();
	} catch (const usage_error &) {
	}
	return std::nullopt;
}

void refuse_options_as_values(CLI::App &cmd)
{
	const CLI::Validator not_an_option(
		[](std::string &value) -> std::string {
			if (value.rfind("--", 0) == 0)
				return "got the option " + tilt::quoted_text(value) +
				       " as the value (after an empty \"--name=\"?); give the value";
			// "-o=FILE" hands CLI11 the value "=FILE": a short option takes none.
			if (value.rfind('=', 0) == 0)
				return "got " + tilt::quoted_text(value) +
				       ": a short option takes its value without '=' (-o FILE, --output=FILE)";
			return {};
		},
		"", "not an option");
	for (CLI::Option *opt : cmd.get_options())
		if (opt->nonpositional() && opt->get_type_name() == "TEXT")
			opt->check(not_an_option);
}

void refuse_empty_values(const CLI::App &cmd, std::initializer_list<std::string_view> may_be_empty)
{
	for (const CLI::Option *opt : cmd.get_options()) {
		if (opt->count() == 0)
			continue;
		bool allowed = false;
		for (const auto name : may_be_empty)
			allowed = allowed || opt->check_lname(std::string(name.substr(name.find_first_not_of('-'))));
		if (allowed)
			continue;
		for (const auto &r : opt->results())
			if (r.empty())
				throw usage_error(opt->get_name(false, true) +
						  " needs a value; it was given empty");
	}
}

std::string format_number(double v)
{
	char buf[64];
	const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
	return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

} // namespace tiltctl
