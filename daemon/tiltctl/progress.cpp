// SPDX-License-Identifier: MIT
#include "progress.hpp"

#include <algorithm>
#include <unistd.h>

namespace tiltctl {

progress::progress(std::FILE *out) : out_(out), tty_(isatty(fileno(out)) == 1) {}

progress::~progress()
{
	finish();
}

void progress::update(const std::string &label, unsigned done, unsigned total)
{
	const unsigned clamped = std::min(done, total);
	const int percent = total == 0 ? 100 : static_cast<int>(100ULL * clamped / total);
	if (label != last_label_) {
		finish();
		last_label_ = label;
		last_percent_ = -1;
	}
	if (tty_) {
		if (percent == last_percent_)
			return;
		constexpr int width = 40;
		const int filled = percent * width / 100;
		std::fprintf(out_, "\r%-6s [%s%s] %3d%% %u/%u", label.c_str(),
			     std::string(static_cast<std::size_t>(filled), '#').c_str(),
			     std::string(static_cast<std::size_t>(width - filled), '-').c_str(),
			     percent, clamped, total);
		drawn_ = true;
	} else {
		// A restarted capture (the part moved) goes back below the last step.
		const int step = percent / 10 * 10;
		if (step == last_percent_)
			return;
		std::fprintf(out_, "capture %s: %d%% (%u/%u)\n", label.c_str(), step, clamped, total);
		last_percent_ = step;
		return;
	}
	last_percent_ = percent;
	std::fflush(out_);
}

void progress::finish()
{
	if (drawn_)
		std::fputc('\n', out_);
	drawn_ = false;
}

} // namespace tiltctl
