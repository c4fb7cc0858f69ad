// Breathing idle: the slow chest rise that keeps a character alive in silence or with every
// gesture off. Its angle is a pure function of time, so any frame rate sees the same motion.
#pragma once

#include <cmath>
#include <numbers>

namespace cadenza::gestures {

struct Breathing {
	float depth_degrees = 2.0f;		  // peak chest pitch, degrees
	float breaths_per_minute = 14.0f; // adult resting rate

	// Chest pitch in radians at `seconds`; positive lifts the chest (rotation about +X).
	float angle(double seconds) const {
		const double phase = 2.0 * std::numbers::pi * breaths_per_minute / 60.0 * seconds;
		return static_cast<float>(depth_degrees * std::numbers::pi / 180.0 * 0.5 * (1.0 - std::cos(phase)));
	}
};

} // namespace cadenza::gestures
