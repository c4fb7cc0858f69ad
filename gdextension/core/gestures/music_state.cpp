#include "core/gestures/music_state.h"

#include <algorithm>
#include <cmath>

namespace cadenza::gestures {

namespace {
// The rest: quiet for a beat and a half (a player keeps time through a beat's rest, and the clock
// may run a little fast), or a second with no beat; it ends at a note or after 50 ms of sound. Two
// and a half beats kept the sway rocking and the head nodding for a second after the last note.
constexpr double rest_beats = 1.5, rest_seconds_without_beat = 1.0, rest_ends_after_seconds = 0.05;
} // namespace

double loudness_level(double envelope, const DynamicsParameters &dynamics) {
	const double db = 20.0 * std::log10(std::max(envelope, 1e-10));
	const double span = std::max(1.0, static_cast<double>(dynamics.loud_db - dynamics.quiet_db));
	return std::clamp((db - dynamics.quiet_db) / span, 0.0, 1.0);
}

void MusicState::update(const features::Frame &frame, const DynamicsParameters &dynamics, double dt) {
	using features::Channel;
	// A broken source must not poison the motion: values outside their meaning are brought into it.
	frame_ = frame;
	for (float &value : frame_.values) {
		value = std::isfinite(value) ? value : 0.0f;
	}
	for (const Channel unit : {Channel::Beat, Channel::BeatPhase, Channel::BeatAccent, Channel::Onset,
				 Channel::OnsetStrength, Channel::Voiced, Channel::PitchConfidence}) {
		frame_[unit] = std::clamp(frame_[unit], 0.0f, 1.0f);
	}
	frame_[Channel::Pitch] = std::clamp(frame_[Channel::Pitch], 0.0f, 127.0f);
	// The music's own time: a performance that starts (or seeks) into the music starts at its frame's time.
	const bool first = !started_;
	time_ = first ? (std::isfinite(frame.time) ? frame.time : 0.0) : time_ + dt;
	started_ = true;
	// A tempo no music has is no tempo: it would make the beat clock spin or stall.
	const double tempo =
			frame_[Channel::Tempo] >= 20.0f && frame_[Channel::Tempo] <= 400.0f ? frame_[Channel::Tempo] : 0.0;
	std::optional<double> beat_seconds_ago;
	if (frame_[Channel::Beat] > 0.0f && tempo > 0.0) {
		beat_seconds_ago = frame_[Channel::BeatPhase] * 60.0 / tempo; // beats are flagged up to a frame late
	}
	clock_.update(dt, tempo, beat_seconds_ago);
	instant_level_ = loudness_level(frame_[Channel::Envelope], dynamics);
	level_.step(instant_level_, dt);
	const bool sound = loudness_level(frame_[Channel::Rms], dynamics) > 0.0;
	quiet_seconds_ = sound ? 0.0 : quiet_seconds_ + dt;
	sound_seconds_ = sound ? sound_seconds_ + dt : 0.0;
	if (quiet_seconds_ > (clock_.rate() > 0.0 ? rest_beats / clock_.rate() : rest_seconds_without_beat)) {
		resting_ = true;
	} else if (frame_[Channel::Onset] > 0.0f || sound_seconds_ >= rest_ends_after_seconds) {
		resting_ = false; // a note, or sound that lasts; a moment of sound with no note does not
	}
	if (instant_level_ > 0.0) {
		silent_seconds_ = 0.0;
		played_ = true;
	} else {
		silent_seconds_ += first ? 0.0 : dt;
	}
}

} // namespace cadenza::gestures
