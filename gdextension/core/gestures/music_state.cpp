#include "core/gestures/music_state.h"

#include <algorithm>
#include <cmath>

namespace cadenza::gestures {

double loudness_level(double envelope, const DynamicsParameters &dynamics) {
	const double db = 20.0 * std::log10(std::max(envelope, 1e-10));
	const double span = std::max(1.0, static_cast<double>(dynamics.loud_db - dynamics.quiet_db));
	return std::clamp((db - dynamics.quiet_db) / span, 0.0, 1.0);
}

void MusicState::update(const features::Frame &frame, const DynamicsParameters &dynamics, double dt) {
	frame_ = frame;
	time_ = started_ ? time_ + dt : 0.0;
	started_ = true;
	using features::Channel;
	const double tempo = frame[Channel::Tempo];
	std::optional<double> beat_seconds_ago;
	if (frame[Channel::Beat] > 0.0f && tempo > 0.0) {
		beat_seconds_ago = frame[Channel::BeatPhase] * 60.0 / tempo; // beats are flagged up to a frame late
	}
	clock_.update(dt, tempo, beat_seconds_ago);
	instant_level_ = loudness_level(frame[Channel::Envelope], dynamics);
	level_.step(instant_level_, dt);
	if (instant_level_ > 0.0) {
		silent_seconds_ = 0.0;
		played_ = true;
	} else {
		silent_seconds_ += time_ > 0.0 ? dt : 0.0;
	}
}

} // namespace cadenza::gestures
