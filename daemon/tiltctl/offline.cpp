// SPDX-License-Identifier: MIT
// Offline subcommands: budget, simulate, calibrate, replay, report.
#include <cmath>
#include <cstdio>

#include "offline_commands.hpp"

namespace tiltctl {

namespace {
nlohmann::json finite_only(const nlohmann::json &v)
{
	if (v.is_number_float())
		return std::isfinite(v.get<double>()) ? v : nlohmann::json(nullptr);
	if (v.is_array() || v.is_object()) {
		nlohmann::json out = v;
		for (auto it = out.begin(); it != out.end(); ++it)
			*it = finite_only(*it);
		return out;
	}
	return v;
}
} // namespace

void print_offline_json(const nlohmann::json &doc)
{
	const std::string text = finite_only(doc).dump(2);
	std::fputs(text.c_str(), stdout);
	std::fputc('\n', stdout);
}

void add_offline_commands(CLI::App &app, context &ctx)
{
	add_budget_command(app, ctx);
	add_simulate_command(app, ctx);
	add_calibrate_command(app, ctx);
	add_replay_command(app, ctx);
	add_report_command(app, ctx);
}

} // namespace tiltctl
