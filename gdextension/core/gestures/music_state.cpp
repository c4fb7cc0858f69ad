#include "core/gestures/music_state.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace cadenza::gestures {

namespace {
// The rest: quiet for a beat and a half (a player keeps time through a beat's rest, and the clock
// may run a little fast), or a second with no beat; it ends at a note or after 50 ms of sound. Two
// and a half beats kept the sway rocking and the head nodding for a second after the last note.
constexpr double rest_beats = 1.5, rest_seconds_without_beat = 1.0, rest_ends_after_seconds = 0.05;

// Relative dynamics. The envelope's 90th percentile over the reference's memory is the
// performance's own "loud": the envelope is shifted so that it reads as loud_db. A quiet performance
// is lifted; a loud one (MIDI's velocities, a mastered recording) is lowered, or every note of it
// would read as full size and its dynamics would not show.
constexpr double max_lift_db = 60.0;  // -72 dBFS forte still reaches loud_db; -100 dBFS is never heard
constexpr double max_lower_db = 24.0; // a +12 dBFS forte (beyond full scale) still reaches loud_db
// Evidence: the lift grows with the seconds heard, from the absolute mapping at the start, so that
// a quiet input's first notes already move the body...
constexpr double evidence_seconds = 0.5;
// ...and only for sound whose level varies as music does (notes, phrases, rests): a steady noise
// floor (a fan, a microphone's hiss, 0.5-1 dB of envelope ripple) must not be lifted into loud music.
// A click track's envelope spans 7 dB between its clicks, a phrase with rests 20 dB and more.
constexpr double steady_spread_db = 2.0, music_spread_db = 4.0;
// The lift follows the reference over a second, so it does not pulse with notes; over the first
// seconds heard it follows faster, from first_response_seconds, while the reference forms.
constexpr double lift_response_seconds = 1.0, first_response_seconds = 0.2, settle_seconds = 4.0;
// The onsets' lift (HeardMusic::strength_lift_db) grows with the onsets heard.
constexpr double evidence_onsets = 8.0;
// A lifted sound counts as sound (ends a rest) only within this of the performance's loud: the
// noise floor under a quiet recording's notes (the test click track's, 37 dB under its clicks) is
// lifted with them, and must still let the music rest.
constexpr double rest_span_db = 35.0;

} // namespace

double loudness_level(double envelope, const DynamicsParameters &dynamics, double lift_db) {
	const double db = db_of(envelope);
	if (db < LoudnessReference::lowest_db) {
		return 0.0;
	}
	const double span = std::max(1.0, static_cast<double>(dynamics.loud_db - dynamics.quiet_db));
	return std::clamp((db + lift_db - dynamics.quiet_db) / span, 0.0, 1.0);
}

void MusicState::follow_dynamics(const HeardFrame &heard, const DynamicsParameters &dynamics, double dt) {
	using features::Channel;
	const double relative = std::clamp(static_cast<double>(dynamics.relative), 0.0, 1.0);
	const double seconds_heard = std::min(heard.envelope_seconds_before, settle_seconds);
	const double response =
			first_response_seconds + (lift_response_seconds - first_response_seconds) * seconds_heard / settle_seconds;
	const double follow = 1.0 - std::exp(-dt / response);
	// The references are kept in absolute mode too, so switching to relative starts informed.
	const double spread = heard.loud_db - heard.quiet_db;
	const double evidence = std::min(1.0, heard.envelope_seconds / evidence_seconds) *
							std::clamp((spread - steady_spread_db) / (music_spread_db - steady_spread_db), 0.0, 1.0);
	const double lift = std::clamp(dynamics.loud_db - heard.loud_db, -max_lower_db, max_lift_db);
	lift_db_ += (relative * evidence * lift - lift_db_) * follow;

	const double strength_evidence = std::min(1.0, heard.strength_onsets / evidence_onsets);
	strength_lift_db_ += (relative * strength_evidence * heard.strength_lift_db - strength_lift_db_) * follow;
	strength_factor_ = std::pow(10.0, strength_lift_db_ / 20.0);
	// As the frame's values are kept: floats.
	onset_strength_ = static_cast<float>(std::min(1.0, heard.frame[Channel::OnsetStrength] * strength_factor_));
	beat_accent_ = static_cast<float>(std::min(1.0, heard.frame[Channel::BeatAccent] * strength_factor_));
}

void MusicState::update(const features::Frame &frame, const DynamicsParameters &dynamics, double dt) {
	shared_ = nullptr;
	step(own_.hear(frame, dt), dynamics, dt);
}

void MusicState::follow(const HeardFrame &heard, const DynamicsParameters &dynamics, double dt) {
	shared_ = &heard;
	step(heard, dynamics, dt);
}

void MusicState::step(const HeardFrame &heard, const DynamicsParameters &dynamics, double dt) {
	using features::Channel;
	const bool first = std::exchange(first_, false);
	time_ = heard.time;
	follow_dynamics(heard, dynamics, dt);
	const features::Frame &frame = heard.frame;
	instant_level_ = loudness_level(frame[Channel::Envelope], dynamics, lift_db_);
	level_.step(instant_level_, dt);
	const double rms = frame[Channel::Rms];
	const bool sound = loudness_level(rms, dynamics) > 0.0 ||
					   (loudness_level(rms, dynamics, lift_db_) > 0.0 && db_of(rms) > heard.loud_db - rest_span_db);
	quiet_seconds_ = sound ? 0.0 : quiet_seconds_ + dt;
	sound_seconds_ = sound ? sound_seconds_ + dt : 0.0;
	if (quiet_seconds_ > (heard.clock.rate() > 0.0 ? rest_beats / heard.clock.rate() : rest_seconds_without_beat)) {
		resting_ = true;
	} else if (frame[Channel::Onset] > 0.0f || sound_seconds_ >= rest_ends_after_seconds) {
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
