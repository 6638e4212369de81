// SPDX-License-Identifier: MIT
// The manager owns tiltd's event loop and wires its parts together: the sensor
// link (sensor_link.hpp) and its event sources, the pipeline, publishing with
// the batched PropertiesChanged and the watchdog, the Calibration service
// (calibration_service.hpp), the GPIO lines, the simulated part's steering and
// the signals. bus.cpp and calibration_bus.cpp marshal D-Bus messages to it.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "alarm.hpp"
#include "bus.hpp"
#include "calibration_service.hpp"
#include "config.hpp"
#include "dropped_samples.hpp"
#include "dummy_steering.hpp"
#include "gpio.hpp"
#include "measure.hpp"
#include "offset_tracking.hpp"
#include "property_values.hpp"
#include "publish_policy.hpp"
#include "sd_handles.hpp"
#include "sensor_link.hpp"
#include "tilt/dummy_backend.hpp"
#include "tilt/pipeline.hpp"

namespace tiltd {

struct startup {
	std::string config_path = "/etc/tiltd/tiltd.conf";
	overrides cli;         // kept for SIGHUP: the command line still wins
	settings initial;      // resolved from config_path and cli
	bus_kind bus = bus_kind::system;
	std::string bus_address;
};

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
	// A getter's answer: readings as last published, everything else live.
	[[nodiscard]] property_value property(property p) const;
	// GetSnapshot's: everything live.
	[[nodiscard]] property_values snapshot() const;
	[[nodiscard]] calibration_service &calibration() { return calibration_; }
	[[nodiscard]] measure_service &measures() { return measures_; }
	// ResetOffsetTracking: forget the periods seen; the empty state is saved.
	void reset_offset_tracking();
	// After a method changed state: announce what changed.
	void changed();

	// The event callbacks (C trampolines in manager.cpp call these).
	void on_samples_ready();
	void on_emit();
	void on_reconnect();
	void on_button();
	void on_reload();
	void on_steer(bool temperature);

private:
	void on_sample(const tilt::sample &s);
	void after_batch(std::size_t n);
	void open_sensor();
	void attach_sensor();
	void sensor_stopped();
	void sensor_stalled();
	void build_pipeline();
	void start_tracking();
	void apply_settings(const settings &s);
	void setup_gpio();
	void publish_reading();
	void mark(std::uint32_t props);
	void notify_status();
	void ping_watchdog(std::chrono::nanoseconds now);
	void arm_reconnect();
	[[nodiscard]] property_values state_values() const;
	[[nodiscard]] std::chrono::nanoseconds now() const;
	[[nodiscard]] calibration_settings calibration_config() const;

	startup startup_;
	settings cfg_;

	event_ptr event_;
	std::optional<tiltd::bus> bus_;
	source_ptr sample_source_;
	source_ptr emit_source_;
	source_ptr reconnect_source_;
	source_ptr button_source_;
	std::vector<source_ptr> signal_sources_;

	sensor_link link_;
	calibration_service calibration_;
	measure_service measures_; // Measure callers: after the bus, answered before it goes
	offset_tracking_service tracking_;
	std::optional<dummy_steering> steering_; // the dummy's steps= and temps=
	std::optional<tilt::pipeline> pipeline_;
	dropped_samples dropped_; // SamplesDropped, from the samples' timestamps

	publish_policy policy_;
	property_values live_;      // the reading now (its reading properties)
	property_values announced_; // the state properties last announced
	std::uint32_t pending_props_ = 0;
	std::chrono::nanoseconds next_publish_{};

	slope_alarm alarm_{0.0, 0.0};
	std::unique_ptr<gpio_output> alarm_line_;
	std::unique_ptr<gpio_button> button_;

	std::uint64_t watchdog_usec_ = 0;
	std::chrono::nanoseconds last_watchdog_{};

	tilt::sample_sink sink_;
};

} // namespace tiltd
