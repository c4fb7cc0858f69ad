// Breathing idle: the slow chest rise that keeps a character alive in silence or with every
// gesture off. A pure function of time, so any frame rate sees the same motion.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/gesture_profile.h"

#include <cmath>
#include <numbers>

namespace cadenza::gestures {

// How far the chest has risen at `seconds`, radians, from 0 (breathed out) to depth_degrees.
inline float breathing_angle(const BreathingParameters &parameters, double seconds) {
	const double phase = 2.0 * std::numbers::pi * parameters.breaths_per_minute / 60.0 * seconds;
	return static_cast<float>(parameters.depth_degrees * std::numbers::pi / 180.0 * 0.5 * (1.0 - std::cos(phase)));
}

// Writes the breath into `out`: the chest and upper chest lean back as they rise, the shoulders
// lift a little with them and the head keeps level.
inline void breathe(const BreathingParameters &parameters, double seconds, BodyOffsets &out) {
	const float rise = breathing_angle(parameters, seconds);
	out[Joint::Chest] += pitch_forward(-0.6f * rise);
	out[Joint::UpperChest] += pitch_forward(-0.4f * rise);
	out[Joint::Neck] += pitch_forward(rise);
	out[Joint::LeftShoulder] += shoulder_raise(Joint::LeftShoulder, 0.3f * rise);
	out[Joint::RightShoulder] += shoulder_raise(Joint::RightShoulder, 0.3f * rise);
}

} // namespace cadenza::gestures
