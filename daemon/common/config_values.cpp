// SPDX-License-Identifier: MIT
#include "config_values.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include <ini.h>

namespace tilt_config {

void set_inih_dialect(on_problem mode, std::size_t max_line)
{
	ini_allow_multiline = false;
	ini_allow_bom = true;
	ini_allow_inline_comments = true;
	ini_allow_no_value = true;
	ini_stop_on_first_error = mode == on_problem::stop;
	ini_use_stack = false;
	ini_allow_realloc = true;
	ini_max_line = static_cast<int>(max_line);
}

std::optional<double> parse_double(const std::string &s)
{
	if (s.empty())
		return std::nullopt;
	errno = 0;
	char *end = nullptr;
	const double v = std::strtod(s.c_str(), &end);
	if (errno != 0 || end == s.c_str() || *end != '\0' || !std::isfinite(v))
		return std::nullopt;
	return v;
}

std::optional<unsigned long> parse_unsigned(const std::string &s)
{
	if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
		return std::nullopt;
	errno = 0;
	const unsigned long v = std::strtoul(s.c_str(), nullptr, 10);
	if (errno != 0)
		return std::nullopt;
	return v;
}

std::string number(double v)
{
	std::ostringstream o;
	o << v;
	return o.str();
}

} // namespace tilt_config
