#include "core/gestures/sustain_lift.h"

#include <algorithm>
#include <numbers>

namespace cadenza::gestures {

void SustainLift::step(const MusicState &music, const LiftParameters &parameters, double dt, BodyOffsets &out) {
	const bool loud = music.instant_level() >= parameters.threshold;
	const bool onset = music.frame()[features::Channel::Onset] > 0.0f;
	held_seconds_ = loud && !onset ? held_seconds_ + dt : 0.0;
	// Sustained: the note has rung `hold_seconds`; the lift then grows with the loudness above
	// the threshold, so louder long notes lift more.
	const double excess = (music.instant_level() - parameters.threshold) / std::max(1e-3f, 1.0f - parameters.threshold);
	const double target = held_seconds_ >= parameters.hold_seconds ? std::clamp(0.5 + 0.5 * excess, 0.0, 1.0) : 0.0;
	lift_.set_response(parameters.response_seconds);
	const auto lift = static_cast<float>(lift_.step(target, dt));
	const float lean = -lift * parameters.lean_degrees * std::numbers::pi_v<float> / 180.0f;
	out[Joint::Spine] += pitch_forward(0.5f * lean);
	out[Joint::Chest] += pitch_forward(0.5f * lean);
	out[Joint::Head] += pitch_forward(0.4f * lean);
	out.root_position += Vec3{0.0f, lift * parameters.rise_centimetres * 0.01f, 0.0f};
}

} // namespace cadenza::gestures
