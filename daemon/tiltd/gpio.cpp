// SPDX-License-Identifier: MIT
#include "gpio.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace tiltd {

namespace {

bool all_digits(const std::string &s)
{
	return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
		return std::isdigit(static_cast<unsigned char>(c)) != 0;
	});
}

gpiod::line find(const gpiod::chip &chip, const std::string &chip_name, const std::string &line)
{
	gpiod::line l = all_digits(line) ? chip.get_line(static_cast<unsigned>(std::stoul(line)))
					 : chip.find_line(line);
	if (!l)
		throw std::runtime_error("GPIO chip " + chip_name + " has no line '" + line + "'");
	return l;
}

} // namespace

gpiod::chip open_gpio_chip(const std::string &spec, const std::filesystem::path &dev_dir)
{
	if (all_digits(spec))
		return gpiod::chip(spec, gpiod::chip::OPEN_BY_NUMBER);
	if (spec.find('/') != std::string::npos)
		return gpiod::chip(spec, gpiod::chip::OPEN_BY_PATH);
	std::error_code ec;
	if (spec.rfind("gpiochip", 0) == 0 && std::filesystem::exists(dev_dir / spec, ec))
		return gpiod::chip((dev_dir / spec).string(), gpiod::chip::OPEN_BY_PATH);

	// By label. libgpiod 1.6's own lookup opens every chip first and gives up
	// when one cannot be opened, and an unprivileged tiltd can open only the
	// chip udev gave it (a board has other chips, root's): skip those.
	std::vector<std::filesystem::path> chips;
	for (const auto &e : std::filesystem::directory_iterator(dev_dir, ec))
		if (e.path().filename().string().rfind("gpiochip", 0) == 0)
			chips.push_back(e.path());
	std::sort(chips.begin(), chips.end());
	int skipped = 0;
	std::string why;
	for (const auto &path : chips) {
		try {
			gpiod::chip c(path.string(), gpiod::chip::OPEN_BY_PATH);
			if (c.label() == spec)
				return c;
		} catch (const std::system_error &e) {
			if (skipped++ == 0)
				why = path.string() + ": " + std::strerror(e.code().value());
		}
	}
	std::string msg = "no GPIO chip labelled '" + spec + "' in " + dev_dir.string();
	if (skipped > 0)
		msg += " among the chips this user can open (" + std::to_string(skipped) +
		       " could not be opened, " + why + ")";
	throw std::system_error(ENODEV, std::generic_category(), msg);
}

gpio_output::gpio_output(const std::string &chip, const std::string &line, bool active_low)
	: chip_(open_gpio_chip(chip)), line_(find(chip_, chip, line))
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
	: chip_(open_gpio_chip(chip)), line_(find(chip_, chip, line)), debounce_(debounce)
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
