// SPDX-License-Identifier: MIT
#include "tilt/replay_backend.hpp"

namespace tilt {

replay_backend::replay_backend(const std::filesystem::path &file) : reader_(file)
{
	const auto &meta = reader_.metadata();
	sample first;
	if (reader_.next(first))
		pending_ = first;
	std::optional<sample> second;
	sample s2;
	if (pending_ && meta.rate_hz <= 0.0 && reader_.next(s2))
		second = s2;

	// A capture without '# model=' / '# serial=' lines is an unidentified part:
	// "" as everywhere (tilt/part_identity.hpp), so the calibration computed from
	// such captures is the same part's.
	info_.model = meta.model;
	info_.serial = meta.serial;
	info_.description = "replay of " + file.string();
	info_.accel_axes = reader_.accel_axes();
	info_.has_gyro = reader_.has_gyro();
	info_.has_temperature = reader_.has_temperature();
	if (meta.rate_hz > 0.0)
		info_.sample_rate_hz = meta.rate_hz;
	else if (second) // the spacing of the first two rows is the best guess left
		info_.sample_rate_hz = 1e9 / static_cast<double>((second->time - pending_->time).count());

	lookahead_ = second;
}

read_status replay_backend::read(const sample_sink &sink, std::size_t max_samples)
{
	std::size_t n = 0;
	while (n < max_samples) {
		if (pending_) {
			sink(*pending_);
			pending_ = lookahead_;
			lookahead_.reset();
			++n;
			continue;
		}
		if (done_)
			break;
		sample s;
		if (!reader_.next(s)) {
			done_ = true;
			break;
		}
		sink(s);
		++n;
	}
	return done_ && !pending_ ? read_status::end_of_data : read_status::ok;
}

} // namespace tilt
