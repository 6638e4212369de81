// SPDX-License-Identifier: MIT
// tiltd's INI configuration (/etc/tiltd/tiltd.conf, read through inih): no text
// makes resolve_settings() throw — every problem is a warning naming its line,
// with outside text escaped — and the command-line form (section.key=value
// overrides) either applies or is refused with config_error.
//
// The input is the file's text; its lines, read as NAME=VALUE, are also tried as
// overrides.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "config.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	const std::string text(reinterpret_cast<const char *>(data), size);

	std::vector<std::string> warnings;
	const tiltd::settings s = tiltd::resolve_settings(text, {}, warnings);
	for (const auto &w : warnings)
		FUZZ_CHECK_MESSAGE(w);
	// A bad value falls back to the default; the alarm's hysteresis is fixed up.
	FUZZ_CHECK(!s.alarm.enabled() || s.alarm.hysteresis < s.alarm.angle);

	tiltd::overrides cli;
	std::istringstream lines(text);
	for (std::string l; std::getline(lines, l);) {
		const auto eq = l.find('=');
		if (eq != std::string::npos)
			cli[l.substr(0, eq)] = l.substr(eq + 1);
	}
	std::vector<std::string> more;
	try {
		(void)tiltd::resolve_settings("", cli, more);
	} catch (const tiltd::config_error &e) {
		FUZZ_CHECK_MESSAGE(e.what());
	}
	return 0;
}
