#include "core/gestures/accent_shrug.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cadenza::gestures {

void AccentShrug::step(const MusicState &music, const ShrugParameters &parameters, double dt, BodyOffsets &out) {
	using features::Channel;
	const features::Frame &frame = music.frame();
	double accent = 0.0;
	if (frame[Channel::Beat] > 0.0f) {
		accent = music.beat_accent();
	}
	if (frame[Channel::Onset] > 0.0f) {
		accent = std::max(accent, music.onset_strength());
	}
	impulse_ *= std::exp(-dt / parameters.release_seconds);
	if (accent >= parameters.threshold) {
		const double over = (accent - parameters.threshold) / std::max(1e-3f, 1.0f - parameters.threshold);
		impulse_ = std::max(impulse_, (0.5 + 0.5 * std::min(over, 1.0)) * music.instant_level());
	}
	const auto lift =
			static_cast<float>(lift_.step(impulse_, dt)) * parameters.lift_degrees * std::numbers::pi_v<float> / 180.0f;
	out[Joint::LeftShoulder] += shoulder_raise(Joint::LeftShoulder, lift);
	out[Joint::RightShoulder] += shoulder_raise(Joint::RightShoulder, lift);
}

} // namespace cadenza::gestures
