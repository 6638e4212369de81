// SPDX-License-Identifier: MIT
// The two optional GPIO lines (libgpiod 1.6): the slope alarm output and the
// level/zero button input. Lines are found by chip (name, path, label or number) and
// line (name or offset). Each owner releases its line when it goes.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>

#include <gpiod.hpp>

namespace tiltd {

// A chip by number, path, name (gpiochipN) or label; throws std::system_error
// naming it. By label it skips the chips of dev_dir that this user cannot
// open, as an unprivileged tiltd cannot open every chip of a board.
[[nodiscard]] gpiod::chip open_gpio_chip(const std::string &spec,
					 const std::filesystem::path &dev_dir = "/dev");

class gpio_output {
public:
	// Throws std::system_error / std::runtime_error naming chip and line.
	gpio_output(const std::string &chip, const std::string &line, bool active_low);
	~gpio_output();
	gpio_output(const gpio_output &) = delete;
	gpio_output &operator=(const gpio_output &) = delete;

	void set(bool active);
	[[nodiscard]] bool value() const { return value_; }

private:
	gpiod::chip chip_;
	gpiod::line line_;
	bool value_ = false;
};

class gpio_button {
public:
	gpio_button(const std::string &chip, const std::string &line, bool active_low,
		    std::chrono::milliseconds debounce);
	~gpio_button();
	gpio_button(const gpio_button &) = delete;
	gpio_button &operator=(const gpio_button &) = delete;

	// Poll for POLLIN in the event loop.
	[[nodiscard]] int fd() const;
	// Read the pending edge events; true when one of them is a press that is not
	// a bounce of the previous one.
	bool read_press();

private:
	gpiod::chip chip_;
	gpiod::line line_;
	std::chrono::milliseconds debounce_;
	std::chrono::nanoseconds last_press_{};
	bool pressed_before_ = false;
};

// Edges closer than `debounce` to the previous accepted press are bounces.
[[nodiscard]] bool accept_press(std::chrono::nanoseconds now, std::chrono::nanoseconds last,
				bool have_last, std::chrono::milliseconds debounce);

} // namespace tiltd
