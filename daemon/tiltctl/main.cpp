// SPDX-License-Identifier: MIT
// tiltctl: offline tools (budget, simulate, calibrate, replay) and the client of tiltd.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "tilt/error.hpp"

int main(int argc, char **argv)
{
	CLI::App app{"tiltctl: inclination tools for ADXC150x-class combo sensors and the "
		     "client of tiltd"};
	app.require_subcommand(1);
	tiltctl::context ctx;
	app.add_flag("--json", ctx.json, "Machine-readable JSON output");
	tiltctl::add_offline_commands(app, ctx);
	tiltctl::add_online_commands(app, ctx);

	try {
		app.parse(argc, argv);
	} catch (const CLI::ParseError &e) {
		const int rc = app.exit(e);
		return rc == 0 ? tiltctl::exit_ok : tiltctl::exit_usage;
	} catch (const tiltctl::usage_error &e) {
		std::fprintf(stderr, "tiltctl: %s\n", e.what());
		return tiltctl::exit_usage;
	} catch (const tilt::error &e) {
		std::fprintf(stderr, "tiltctl: %s\n", e.what());
		return tiltctl::exit_failure;
	} catch (const std::exception &e) {
		std::fprintf(stderr, "tiltctl: error: %s\n", e.what());
		return tiltctl::exit_failure;
	}
	return ctx.result;
}
