// SPDX-License-Identifier: MIT
// tiltctl measure --accuracy DEG --timeout S: tiltd's Measure, "one reading at
// least this accurate", with its MeasureProgress shown on stderr while tiltd
// averages, and the reading on stdout (--json: one object).
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "bus_client.hpp"
#include "commands.hpp"
#include "online_support.hpp"
#include "prompt.hpp"

namespace tiltctl {
namespace {

// The reply waits this much longer than the measurement may take.
constexpr auto reply_margin = std::chrono::seconds(10);

struct measure_state {
	bool tty = false;
	bool drawn = false;
	std::chrono::steady_clock::time_point last_line{};
	pending_reply call;
	std::exception_ptr error;
};

std::string degrees_text(double v)
{
	if (std::isnan(v))
		return "n/a";
	std::array<char, 32> buf{};
	std::snprintf(buf.data(), buf.size(), "%.3f°", v);
	return buf.data();
}

// On a terminal one redrawn line; in a log a line a second at most.
void show_progress(measure_state &st, double accuracy, double target, std::uint32_t samples,
		   bool stationary)
{
	const std::string line = "measuring: ± " + degrees_text(accuracy) + " (target ± " +
				 degrees_text(target) + "), " + std::to_string(samples) +
				 " samples, " + (stationary ? "at rest" : "moving");
	if (st.tty) {
		std::fprintf(stderr, "\r%-72s", line.c_str());
		std::fflush(stderr);
		st.drawn = true;
		return;
	}
	const auto now = std::chrono::steady_clock::now();
	if (now - st.last_line < std::chrono::seconds(1))
		return;
	st.last_line = now;
	std::fprintf(stderr, "%s\n", line.c_str());
}

extern "C" int on_measure_progress(sd_bus_message *m, void *userdata, sd_bus_error *)
{
	auto *st = static_cast<measure_state *>(userdata);
	try {
		double accuracy = 0.0;
		double target = 0.0;
		std::uint32_t samples = 0;
		int stationary = 0;
		check(sd_bus_message_read(m, "ddub", &accuracy, &target, &samples, &stationary),
		      "Failed to read MeasureProgress");
		show_progress(*st, accuracy, target, samples, stationary != 0);
	} catch (...) {
		st->error = std::current_exception();
	}
	return 0;
}

void cmd_measure(context &ctx, const bus_options &opts, double accuracy, unsigned timeout_s)
{
	bus_client bus(opts);
	measure_state st;
	st.tty = isatty(STDERR_FILENO) == 1;

	sd_bus_slot *raw = nullptr;
	check(sd_bus_match_signal(bus.get(), &raw, tiltd_service, tiltd_path, tiltd_interface,
				  "MeasureProgress", on_measure_progress, &st),
	      "Failed to subscribe to MeasureProgress");
	slot_ptr progress_slot{raw};

	sd_bus_message *m = nullptr;
	check(sd_bus_message_new_method_call(bus.get(), &m, tiltd_service, tiltd_path,
					     tiltd_interface, "Measure"),
	      "Failed to create Measure");
	message_ptr call{m};
	check(sd_bus_message_append(call.get(), "du", accuracy, static_cast<std::uint32_t>(timeout_s)),
	      "Failed to append");
	const auto wait = std::chrono::duration_cast<std::chrono::microseconds>(
		std::chrono::seconds(timeout_s) + reply_margin);
	raw = nullptr;
	check(sd_bus_call_async(bus.get(), &raw, call.get(), on_pending_reply, &st.call,
				static_cast<std::uint64_t>(wait.count())),
	      "Failed to call Measure");
	slot_ptr reply_slot{raw};

	install_interrupt_handler();
	bus.run_until([&] { return st.call.done || st.error; }, std::chrono::steady_clock::time_point::max());
	if (st.drawn)
		std::fputc('\n', stderr);
	if (st.error)
		std::rethrow_exception(st.error);
	if (!st.call.done)
		// Leaving the bus is enough: tiltd forgets a caller that is gone.
		throw prompt_cancelled("interrupted; the measurement was abandoned");
	// The async call's own timeout names NoReply: tiltd did not answer.
	st.call.throw_if_error();

	double pitch = 0.0;
	double roll = 0.0;
	double acc = 0.0;
	double temperature = 0.0;
	std::uint32_t samples = 0;
	check(sd_bus_message_read(st.call.reply.get(), "ddddu", &pitch, &roll, &acc, &temperature, &samples),
	      "Failed to read the reply of Measure");
	if (ctx.json) {
		print_json({{"Pitch", pitch},
			    {"Roll", roll},
			    {"Accuracy", acc},
			    {"Temperature", temperature},
			    {"Samples", samples}});
		return;
	}
	std::printf("Pitch:        %+.3f°\n", pitch);
	std::printf("Roll:         %+.3f°\n", roll);
	std::printf("Accuracy:     ± %.3f° (asked ± %.3f°)\n", acc, accuracy);
	std::printf("Temperature:  %.1f °C\n", temperature);
	std::printf("Samples:      %u\n", samples);
}

} // namespace

void add_measure_command(CLI::App &app, context &ctx)
{
	auto *cmd = app.add_subcommand("measure", "Wait for one reading at least as accurate as "
						  "--accuracy (tiltd averages longer while the part "
						  "rests) and print it");
	auto opts = std::make_shared<bus_options>();
	auto accuracy = std::make_shared<double>(0.0);
	auto timeout = std::make_shared<unsigned>(30);
	add_bus_options(*cmd, *opts);
	cmd->add_option("--accuracy,-a", *accuracy, "The bound the reading's Accuracy must meet, ± degrees")
		->required()
		->check(CLI::Range(1e-6, 90.0));
	cmd->add_option("--timeout,-t", *timeout, "Give up after S seconds (1..3600)")
		->check(CLI::Range(1u, 3600u))
		->capture_default_str();
	cmd->callback([&ctx, opts, accuracy, timeout] {
		run_online(ctx, [&] { cmd_measure(ctx, *opts, *accuracy, *timeout); });
	});
}

} // namespace tiltctl
