#include "core/gestures/breathing.h"

#include <cmath>
#include <numbers>

namespace cadenza::gestures {

float Breathing::step(const BreathingParameters &parameters, double dt) {
	breaths_ += started_ ? parameters.breaths_per_minute / 60.0 * dt : 0.0;
	breaths_ -= std::floor(breaths_);
	started_ = true;
	const double depth = parameters.depth_degrees * std::numbers::pi / 180.0;
	return static_cast<float>(depth * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * breaths_)));
}

void Breathing::apply(float rise, BodyOffsets &out) {
	out[Joint::Chest] += pitch_forward(-0.6f * rise);
	out[Joint::UpperChest] += pitch_forward(-0.4f * rise);
	out[Joint::Neck] += pitch_forward(rise);
	out[Joint::LeftShoulder] += shoulder_raise(Joint::LeftShoulder, 0.3f * rise);
	out[Joint::RightShoulder] += shoulder_raise(Joint::RightShoulder, 0.3f * rise);
}

} // namespace cadenza::gestures
