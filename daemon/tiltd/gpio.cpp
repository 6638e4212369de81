// SPDX-License-Identifier: MIT
#include "gpio.hpp"

#include <cctype>
#include <stdexcept>

namespace tiltd {

namespace {

gpiod::line find(const gpiod::chip &chip, const std::string &chip_name, const std::string &line)
{
	bool numeric = !line.empty();
	for (char c : line)
		numeric = numeric && std::isdigit(static_cast<unsigned char>(c));
	gpiod::line l = numeric ? chip.get_line(static_cast<unsigned>(std::stoul(line)))
				: chip.find_line(line);
	if (!l)
		throw std::runtime_error("GPIO chip " + chip_name + " has no line '" + line + "'");
	return l;
}

} // namespace

gpio_output::gpio_output(const std::string &chip, const std::string &line, bool active_low)
	: chip_(chip, gpiod::chip::OPEN_LOOKUP), line_(find(chip_, chip, line))
{
	gpiod::line_request req;
	req.consumer = "tiltd-alarm";
	req.request_type = gpiod::line_request::DIRECTION_OUTPUT;
	if (active_low)
		req.flags = gpiod::line_request::FLAG_ACTIVE_LOW;
	line_.request(req, 0);
}

gpio_output::~gpio_output()
{
	try {
		line_.set_value(0);
		line_.release();
	} catch (...) {
		// The chip went away: there is nothing left to release.
	}
}

void gpio_output::set(bool active)
{
	if (active == value_)
		return;
	line_.set_value(active ? 1 : 0);
	value_ = active;
}

gpio_button::gpio_button(const std::string &chip, const std::string &line, bool active_low,
			 std::chrono::milliseconds debounce)
	: chip_(chip, gpiod::chip::OPEN_LOOKUP), line_(find(chip_, chip, line)), debounce_(debounce)
{
	gpiod::line_request req;
	req.consumer = "tiltd-button";
	// With FLAG_ACTIVE_LOW the kernel reports the logical edge: a press is
	// always a rising edge here.
	req.request_type = gpiod::line_request::EVENT_RISING_EDGE;
	if (active_low)
		req.flags = gpiod::line_request::FLAG_ACTIVE_LOW;
	line_.request(req);
}

gpio_button::~gpio_button()
{
	try {
		line_.release();
	} catch (...) {
		// As for the output line.
	}
}

int gpio_button::fd() const { return line_.event_get_fd(); }

bool gpio_button::read_press()
{
	bool press = false;
	for (const auto &ev : line_.event_read_multiple()) {
		if (ev.event_type != gpiod::line_event::RISING_EDGE)
			continue;
		if (accept_press(ev.timestamp, last_press_, pressed_before_, debounce_)) {
			press = true;
			last_press_ = ev.timestamp;
			pressed_before_ = true;
		}
	}
	return press;
}

bool accept_press(std::chrono::nanoseconds now, std::chrono::nanoseconds last, bool have_last,
		  std::chrono::milliseconds debounce)
{
	return !have_last || now - last >= debounce;
}

} // namespace tiltd
