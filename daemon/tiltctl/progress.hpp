// SPDX-License-Identifier: MIT
// Progress of a capture on stderr: a redrawn bar on a terminal, and plain
// "NN%" lines (every 10 %) when stderr is a file or a pipe, so logs stay short.
#pragma once

#include <cstdio>
#include <string>

namespace tiltctl {

class progress {
public:
	explicit progress(std::FILE *out = stderr);
	~progress();
	progress(const progress &) = delete;
	progress &operator=(const progress &) = delete;

	void update(const std::string &label, unsigned done, unsigned total);
	// Ends the bar's line (a terminal only); later output starts on a new line.
	void finish();

private:
	std::FILE *out_;
	bool tty_;
	bool drawn_ = false;
	int last_percent_ = -1;
	std::string last_label_;
};

} // namespace tiltctl
