#include "core/gestures/pitch_follow.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {
constexpr double octave = 12.0;
} // namespace

void PitchFollow::step(const MusicState &music, const PitchFollowParameters &parameters, double dt, BodyOffsets &out) {
	using features::Channel;
	const features::Frame &frame = music.frame();
	double target = 0.0;
	if (frame[Channel::Voiced] > 0.0f && std::isfinite(frame[Channel::Pitch])) {
		const double pitch = frame[Channel::Pitch];
		if (!heard_) {
			recent_pitch_ = pitch;
			heard_ = true;
		}
		recent_pitch_ += (pitch - recent_pitch_) * (1.0 - std::exp(-dt / parameters.memory_seconds));
		target = std::clamp(pitch - recent_pitch_, -octave, octave) * music.level();
	}
	const double height = height_.step(target, dt) / octave;
	const auto degree = std::numbers::pi_v<float> / 180.0f;
	const auto head = static_cast<float>(height * parameters.head_degrees_per_octave) * degree;
	const auto shoulders = static_cast<float>(height * parameters.shoulder_degrees_per_octave) * degree;
	out[Joint::Head] += pitch_forward(-head); // chin up for higher notes
	out[Joint::LeftShoulder] += shoulder_raise(Joint::LeftShoulder, shoulders);
	out[Joint::RightShoulder] += shoulder_raise(Joint::RightShoulder, shoulders);
}

} // namespace cadenza::gestures
