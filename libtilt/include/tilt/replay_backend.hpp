// SPDX-License-Identifier: MIT
// A backend over a CSV capture (capture_file.hpp): every row becomes a sample, as
// fast as asked (unpaced, poll_fd() = -1), then end_of_data.
#pragma once

#include <filesystem>
#include <optional>

#include "tilt/backend.hpp"
#include "tilt/capture_file.hpp"

namespace tilt {

class replay_backend final : public backend {
public:
	// Reads the metadata, the header and the first row now, so info() is complete;
	// throws csv_error for a malformed beginning.
	explicit replay_backend(const std::filesystem::path &file);

	[[nodiscard]] const sensor_info &info() const override { return info_; }
	[[nodiscard]] int poll_fd() const override { return -1; }
	// Returns end_of_data once the file is exhausted (possibly in the same call that
	// delivered the last rows). A malformed row throws csv_error naming file, line
	// and column; the rows before it were delivered.
	read_status read(const sample_sink &sink, std::size_t max_samples) override;

	[[nodiscard]] const capture_metadata &metadata() const { return reader_.metadata(); }

private:
	capture_reader reader_;
	sensor_info info_;
	// Up to two rows read ahead for info(): delivered first, in order.
	std::optional<sample> pending_;
	std::optional<sample> lookahead_;
	bool done_ = false;
};

} // namespace tilt
