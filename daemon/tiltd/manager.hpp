// SPDX-License-Identifier: MIT
// The manager owns tiltd's state and every event source: the backend and its
// sample source, the pipeline, the publishing and the batched PropertiesChanged
// emission, the capture in progress, the GPIO lines, signals and the watchdog.
// bus.cpp and calibration_bus.cpp only marshal D-Bus messages to and from it.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "alarm.hpp"
#include "capture_session.hpp"
#include "config.hpp"
#include "dummy_steering.hpp"
#include "gpio.hpp"
#include "publish_policy.hpp"
#include "sd_handles.hpp"
#include "tilt/backend.hpp"
#include "tilt/calibrate.hpp"
#include "tilt/calibration.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/pipeline.hpp"

namespace tiltd {

inline constexpr const char *bus_name = "org.tiltd.Tilt1";
inline constexpr const char *object_path = "/org/tiltd/Tilt1";
inline constexpr const char *main_interface = "org.tiltd.Tilt1";
inline constexpr const char *calibration_interface = "org.tiltd.Tilt1.Calibration";

enum class bus_kind { system, session, address };

struct startup {
	std::string config_path = "/etc/tiltd/tiltd.conf";
	overrides cli;         // kept for SIGHUP: the command line still wins
	settings initial;      // resolved from config_path and cli
	bus_kind bus = bus_kind::system;
	std::string bus_address;
};

// Builds the backend the settings ask for; throws tilt::error when it cannot.
using backend_factory = std::function<std::unique_ptr<tilt::backend>(const settings &)>;
[[nodiscard]] std::unique_ptr<tilt::backend> make_backend(const settings &s);
// The dummy backend's scenario spec (see backend_factory.cpp); throws backend_error.
[[nodiscard]] tilt::dummy_config parse_dummy_scenario(const std::string &spec, unsigned long seed,
						      double rate);

class manager {
public:
	explicit manager(startup s, backend_factory factory = make_backend);
	~manager();
	manager(const manager &) = delete;
	manager &operator=(const manager &) = delete;

	// Runs the event loop until SIGTERM/SIGINT or the bus goes; the exit code.
	int run();

	// --- for the bus glue -------------------------------------------------
	[[nodiscard]] sd_bus *bus() const { return bus_.get(); }
	[[nodiscard]] const reading_values &published() const { return policy_.published(); }
	[[nodiscard]] reading_values live() const { return live_; }
	[[nodiscard]] std::string calibration_state() const;
	[[nodiscard]] double sample_rate() const;
	[[nodiscard]] const std::string &sensor_state() const { return sensor_state_; }
	[[nodiscard]] std::string sensor_description() const;

	// Calibration methods; each throws bus_error with the reply's error name.
	// Capture replies later through `message` (the manager keeps a reference).
	void capture(sd_bus_message *message, const std::string &position, unsigned samples);
	void cancel_capture();
	[[nodiscard]] std::string compute(const std::string &method);
	[[nodiscard]] std::string inspect() const;
	void commit();
	void reset(bool factory);
	[[nodiscard]] std::string export_calibration() const;
	void import_calibration(const std::string &text);
	[[nodiscard]] const std::vector<tilt::capture_result> &captures() const { return captures_; }
	[[nodiscard]] bool capturing() const { return capture_.has_value(); }
	[[nodiscard]] bool pending() const { return pending_.has_value(); }

	// The calibration file: <state_dir>/calibration.json.
	[[nodiscard]] std::filesystem::path calibration_path() const;

private:
	// Event callbacks (static trampolines in manager.cpp call these).
	void on_samples_ready();
	void on_emit();
	void on_reconnect();
	void on_button();
	void on_reload();
	void on_steer(bool temperature);

	void on_sample(const tilt::sample &s);
	void after_batch(std::size_t n);
	void open_backend();
	void attach_backend();
	void detach_backend();
	void lose_backend(const std::string &why, const char *state);
	void set_sensor_state(const char *state);
	void build_pipeline();
	void load_stored_calibration();
	void apply_settings(const settings &s);
	void setup_gpio();
	void publish_reading();
	void mark(std::uint32_t props);
	void finish_capture();
	void fail_capture(const char *error_name, std::string message);
	void start_capture(const std::string &position, unsigned samples, message_ptr reply_to);
	void button_zero_calibration(const tilt::capture_result &level);
	void save_and_apply(const tilt::calibration &cal);
	void notify_status();
	void ping_watchdog(std::chrono::nanoseconds now);
	[[nodiscard]] std::chrono::nanoseconds now() const;
	[[nodiscard]] std::uint64_t to_realtime_us(std::chrono::nanoseconds sample_time);
	[[nodiscard]] tilt::pipeline_config pipeline_config() const;

	startup startup_;
	settings cfg_;
	backend_factory factory_;

	event_ptr event_;
	bus_ptr bus_;
	std::vector<slot_ptr> slots_;
	source_ptr sample_source_;
	source_ptr emit_source_;
	source_ptr reconnect_source_;
	source_ptr button_source_;
	std::vector<source_ptr> signal_sources_;

	std::unique_ptr<tilt::backend> backend_;
	std::optional<dummy_steering> steering_; // the dummy's steps= and temps=
	tilt::matrix3 mount_ = tilt::identity3;
	std::optional<tilt::pipeline> pipeline_;
	tilt::calibration active_;
	publish_policy policy_;
	reading_values live_;
	std::string sensor_state_ = "no-sensor";
	std::uint32_t pending_props_ = 0;
	std::chrono::nanoseconds next_publish_{};

	bool paced_by_timer_ = false;
	// Replay pacing: samples owed since the last timer tick.
	double replay_credit_ = 0.0;
	std::chrono::nanoseconds replay_last_{};

	// Mapping of sample time to CLOCK_REALTIME, fixed per connection.
	std::optional<std::int64_t> realtime_offset_ns_;

	std::optional<capture_session> capture_;
	message_ptr capture_reply_; // empty for a button capture
	bool capture_progress_due_ = false;
	std::vector<tilt::capture_result> captures_;
	std::optional<tilt::calibration> pending_;
	bool stored_file_refused_ = false;

	slope_alarm alarm_{0.0, 0.0};
	std::unique_ptr<gpio_output> alarm_line_;
	std::unique_ptr<gpio_button> button_;

	std::uint64_t watchdog_usec_ = 0;
	std::chrono::nanoseconds last_watchdog_{};
	std::uint64_t samples_total_ = 0;
	std::uint64_t liveness_mark_ = 0; // samples_total_ at the last liveness check
	std::uint64_t read_failures_ = 0;

	tilt::sample_sink sink_;

	friend struct manager_callbacks;
};

} // namespace tiltd
