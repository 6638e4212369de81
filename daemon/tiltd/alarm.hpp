// SPDX-License-Identifier: MIT
// "Parked on a slope steeper than N°": asserted when |pitch| or |roll| exceeds the
// angle, released only when both are back below angle − hysteresis, so a vehicle
// rocking at the threshold does not toggle the line.
#pragma once

namespace tiltd {

class slope_alarm {
public:
	slope_alarm(double angle_deg, double hysteresis_deg)
		: angle_(angle_deg), hysteresis_(hysteresis_deg) {}

	// Feed a reading; returns the new state. A missing reading (NaN) keeps the
	// state: no information is no reason to release or assert.
	bool update(double pitch_deg, double roll_deg);
	[[nodiscard]] bool active() const { return active_; }

	void set_thresholds(double angle_deg, double hysteresis_deg)
	{
		angle_ = angle_deg;
		hysteresis_ = hysteresis_deg;
	}

private:
	double angle_;
	double hysteresis_;
	bool active_ = false;
};

} // namespace tiltd
