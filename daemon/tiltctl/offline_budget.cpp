// SPDX-License-Identifier: MIT
// tiltctl budget: the article's Table 1 reproduced, and what-if budgets.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "offline_commands.hpp"
#include "tilt/budget.hpp"

namespace tiltctl {

namespace {

struct budget_options {
	double sensitivity_mg = 0.0;
	double offset_mg = 0.0;
	double nonlinearity_mg = 0.0;
	double offset_variation_mg = 0.0;
	double noise_rms_mg = 0.0;
	std::size_t averaging = 1;
	double k = 6.0;
	double runs = 0.0;
	double exceedances = 0.0;
	std::vector<CLI::Option *> custom; // any of these given: a custom column
	CLI::Option *k_opt = nullptr;
	CLI::Option *runs_opt = nullptr;
	CLI::Option *exceedances_opt = nullptr;
};

void require_mg(const char *name, double v)
{
	if (!std::isfinite(v) || v < 0.0)
		throw usage_error(std::string(name) + " must be a finite value >= 0 mg, not " +
				  std::to_string(v));
}

// Unspecified terms keep Table 1's after-calibration values, so a what-if names
// only what it changes ("--averaging 1000").
tilt::budget_inputs custom_inputs(const budget_options &o)
{
	tilt::budget_inputs in = tilt::table1_after();
	auto given = [](const CLI::Option *opt) { return opt->count() > 0; };
	if (given(o.custom[0])) {
		require_mg("--sensitivity-mg", o.sensitivity_mg);
		in.sensitivity_error = tilt::milli_g(o.sensitivity_mg);
	}
	if (given(o.custom[1])) {
		require_mg("--offset-mg", o.offset_mg);
		in.initial_offset = tilt::milli_g(o.offset_mg);
	}
	if (given(o.custom[2])) {
		require_mg("--nonlinearity-mg", o.nonlinearity_mg);
		in.nonlinearity = tilt::milli_g(o.nonlinearity_mg);
	}
	if (given(o.custom[3])) {
		require_mg("--offset-variation-mg", o.offset_variation_mg);
		in.offset_variation = tilt::milli_g(o.offset_variation_mg);
	}
	if (given(o.custom[4])) {
		require_mg("--noise-rms-mg", o.noise_rms_mg);
		in.noise_rms = tilt::milli_g(o.noise_rms_mg);
	}
	if (given(o.custom[5])) {
		if (o.averaging < 1)
			throw usage_error("--averaging must be at least 1 sample");
		in.averaging = o.averaging;
	}
	if (given(o.k_opt)) {
		if (!std::isfinite(o.k) || o.k <= 0.0)
			throw usage_error("--k must be a finite factor > 0");
		in.k_sigma = o.k;
	}
	if (given(o.runs_opt)) {
		if (!std::isfinite(o.runs) || o.runs < 1.0)
			throw usage_error("--runs must be at least 1 (the runs over the lifetime)");
		if (!std::isfinite(o.exceedances) || o.exceedances <= 0.0 || o.exceedances >= o.runs)
			throw usage_error("--exceedances must be > 0 and below --runs");
		in.k_sigma = tilt::k_sigma_for_mission(o.runs, o.exceedances);
	}
	return in;
}

nlohmann::json to_json(const std::string &name, const tilt::budget_result &r)
{
	return {
		{"name", name},
		{"sensitivity_mg", r.sensitivity_error.value()},
		{"initial_offset_mg", r.initial_offset.value()},
		{"nonlinearity_mg", r.nonlinearity.value()},
		{"offset_variation_mg", r.offset_variation.value()},
		{"noise_mg", r.noise.value()},
		{"noise_rms_mg", r.inputs.noise_rms.value()},
		{"averaging", r.inputs.averaging},
		{"k_sigma", r.inputs.k_sigma},
		{"total_mg", r.total.value()},
		{"worst_case_deg", r.worst_case.value()},
	};
}

void run_budget(const budget_options &o, context &ctx)
{
	std::vector<std::pair<std::string, tilt::budget_result>> columns{
		{"Before", tilt::compute_budget(tilt::table1_before())},
		{"After", tilt::compute_budget(tilt::table1_after())},
	};
	bool custom = false;
	for (const auto *opt : o.custom)
		custom = custom || opt->count() > 0;
	custom = custom || o.k_opt->count() > 0 || o.runs_opt->count() > 0;
	if (custom)
		columns.emplace_back("Custom", tilt::compute_budget(custom_inputs(o)));

	if (ctx.json) {
		nlohmann::json doc{{"columns", nlohmann::json::array()}};
		for (const auto &[name, r] : columns)
			doc["columns"].push_back(to_json(name, r));
		doc["article"] = {{"before_total_mg", 129.0}, {"before_worst_case_deg", 7.4},
				  {"after_total_mg", 22.4}, {"after_worst_case_deg", 1.28}};
		print_offline_json(doc);
		return;
	}
	const std::string table = tilt::format_budget_table(columns);
	std::fputs(table.c_str(), stdout);
	if (!table.empty() && table.back() != '\n')
		std::fputc('\n', stdout);
	std::printf("Article (Table 1): 129 mg -> 7.4 deg before, 22.4 mg -> 1.28 deg after.\n");
}

} // namespace

// Beyond this the noise term is 0.0 mg in every digit printed; a negative
// number would wrap to 2^64 - 1 in the std::size_t.
constexpr std::size_t max_averaging = 1000000000;

void add_budget_command(CLI::App &app, context &ctx)
{
	auto o = std::make_shared<budget_options>();
	auto *cmd = app.add_subcommand(
		"budget", "Worst-case error budget: the article's Table 1 (before and after "
			  "calibration) and a custom column from the options; unspecified "
			  "terms keep Table 1's after-calibration values");
	o->custom.push_back(cmd->add_option("--sensitivity-mg", o->sensitivity_mg,
					    "Sensitivity error at 1 g (mg)"));
	o->custom.push_back(cmd->add_option("--offset-mg", o->offset_mg, "Initial absolute offset (mg)"));
	o->custom.push_back(cmd->add_option("--nonlinearity-mg", o->nonlinearity_mg,
					    "Nonlinearity over the range used (mg)"));
	o->custom.push_back(cmd->add_option("--offset-variation-mg", o->offset_variation_mg,
					    "Offset variation over temperature, stress, ageing (mg)"));
	o->custom.push_back(cmd->add_option("--noise-rms-mg", o->noise_rms_mg,
					    "Noise per sample, rms (mg)"));
	o->custom.push_back(cmd->add_option("--averaging", o->averaging, "Samples averaged (n >= 1)")
				    ->check(CLI::Range(std::size_t{1}, max_averaging)));
	o->k_opt = cmd->add_option("--k", o->k, "Peak noise factor: peak = k * rms / sqrt(n)");
	o->runs_opt = cmd->add_option("--runs", o->runs,
				      "Runs over the lifetime (M): derive k from --exceedances");
	o->exceedances_opt = cmd->add_option("--exceedances", o->exceedances,
					     "Allowed exceedances of the worst case over --runs (E)");
	o->runs_opt->needs(o->exceedances_opt);
	o->exceedances_opt->needs(o->runs_opt);
	o->k_opt->excludes(o->runs_opt);
	cmd->callback([o, &ctx] { run_budget(*o, ctx); });
}

} // namespace tiltctl
