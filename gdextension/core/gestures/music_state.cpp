#include "core/gestures/music_state.h"

#include <algorithm>
#include <cmath>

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
constexpr double loud_percentile = 0.9, quiet_percentile = 0.1;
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
// Onset strengths (a MIDI note's velocity / 127; the audio analysis already scales its own to the
// recent peak): the 90th percentile of recent onsets is lifted to a forte's velocity, at most 4 times.
constexpr double forte_strength_db = -2.076; // 20 log10(100 / 127): velocity 100
constexpr double max_strength_lift_db = 12.0, evidence_onsets = 8.0;
// A lifted sound counts as sound (ends a rest) only within this of the performance's loud: the
// noise floor under a quiet recording's notes (the test click track's, 37 dB under its clicks) is
// lifted with them, and must still let the music rest.
constexpr double rest_span_db = 35.0;

double db_of(double amplitude) {
	return 20.0 * std::log10(std::max(amplitude, 1e-10));
}

} // namespace

double loudness_level(double envelope, const DynamicsParameters &dynamics, double lift_db) {
	const double db = db_of(envelope);
	if (db < LoudnessReference::lowest_db) {
		return 0.0;
	}
	const double span = std::max(1.0, static_cast<double>(dynamics.loud_db - dynamics.quiet_db));
	return std::clamp((db + lift_db - dynamics.quiet_db) / span, 0.0, 1.0);
}

void MusicState::follow_dynamics(const DynamicsParameters &dynamics, double dt) {
	using features::Channel;
	const double relative = std::clamp(static_cast<double>(dynamics.relative), 0.0, 1.0);
	const double heard = std::min(envelope_reference_.weight(), settle_seconds);
	const double response =
			first_response_seconds + (lift_response_seconds - first_response_seconds) * heard / settle_seconds;
	const double follow = 1.0 - std::exp(-dt / response);
	// The references are kept in absolute mode too, so switching to relative starts informed.
	envelope_reference_.forget(dt);
	envelope_reference_.add(db_of(frame_[Channel::Envelope]), dt);
	const double loud = envelope_reference_.percentile(loud_percentile);
	loud_reference_db_ = loud;
	const double spread = loud - envelope_reference_.percentile(quiet_percentile);
	const double evidence = std::min(1.0, envelope_reference_.weight() / evidence_seconds) *
							std::clamp((spread - steady_spread_db) / (music_spread_db - steady_spread_db), 0.0, 1.0);
	const double lift = std::clamp(dynamics.loud_db - loud, -max_lower_db, max_lift_db);
	lift_db_ += (relative * evidence * lift - lift_db_) * follow;

	strength_reference_.forget(dt);
	if (frame_[Channel::Onset] > 0.0f) {
		strength_reference_.add(db_of(frame_[Channel::OnsetStrength]), 1.0);
	}
	const double strength_evidence = std::min(1.0, strength_reference_.weight() / evidence_onsets);
	const double strength_lift =
			std::clamp(forte_strength_db - strength_reference_.percentile(loud_percentile), 0.0, max_strength_lift_db);
	strength_lift_db_ += (relative * strength_evidence * strength_lift - strength_lift_db_) * follow;
	strength_factor_ = std::pow(10.0, strength_lift_db_ / 20.0);
	for (const Channel strength : {Channel::OnsetStrength, Channel::BeatAccent}) {
		frame_[strength] = static_cast<float>(std::min(1.0, frame_[strength] * strength_factor_));
	}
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
	follow_dynamics(dynamics, dt);
	instant_level_ = loudness_level(frame_[Channel::Envelope], dynamics, lift_db_);
	level_.step(instant_level_, dt);
	const double rms = frame_[Channel::Rms];
	const bool sound = loudness_level(rms, dynamics) > 0.0 || (loudness_level(rms, dynamics, lift_db_) > 0.0 &&
																	  db_of(rms) > loud_reference_db_ - rest_span_db);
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
