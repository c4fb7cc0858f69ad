#include "core/gestures/heard_music.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace cadenza::gestures {

double db_of(double amplitude) {
	return 20.0 * std::log10(std::max(amplitude, 1e-10));
}

const HeardFrame &HeardMusic::hear(const features::Frame &frame, double dt) {
	using features::Channel;
	HeardFrame &h = heard_;
	// A broken source must not poison the motion: values outside their meaning are brought into it.
	h.frame = frame;
	for (float &value : h.frame.values) {
		value = std::isfinite(value) ? value : 0.0f;
	}
	for (const Channel unit : {Channel::Beat, Channel::BeatPhase, Channel::BeatAccent, Channel::Onset,
				 Channel::OnsetStrength, Channel::Voiced, Channel::PitchConfidence}) {
		h.frame[unit] = std::clamp(h.frame[unit], 0.0f, 1.0f);
	}
	h.frame[Channel::Pitch] = std::clamp(h.frame[Channel::Pitch], 0.0f, 127.0f);
	// The music's own time: a performance that starts (or seeks) into the music starts at its frame's time.
	h.time = started_ ? h.time + dt : (std::isfinite(frame.time) ? frame.time : 0.0);
	started_ = true;
	// A tempo no music has is no tempo: it would make the beat clock spin or stall.
	const double tempo =
			h.frame[Channel::Tempo] >= 20.0f && h.frame[Channel::Tempo] <= 400.0f ? h.frame[Channel::Tempo] : 0.0;
	std::optional<double> beat_seconds_ago;
	if (h.frame[Channel::Beat] > 0.0f && tempo > 0.0) {
		beat_seconds_ago = h.frame[Channel::BeatPhase] * 60.0 / tempo; // beats are flagged up to a frame late
	}
	h.clock.update(dt, tempo, beat_seconds_ago);

	h.envelope_seconds_before = envelope_reference_.weight();
	envelope_reference_.forget(dt);
	envelope_reference_.add(db_of(h.frame[Channel::Envelope]), dt);
	h.envelope_seconds = envelope_reference_.weight();
	h.loud_db = envelope_reference_.percentile(loud_percentile);
	h.quiet_db = envelope_reference_.percentile(quiet_percentile);

	strength_reference_.forget(dt);
	if (h.frame[Channel::Onset] > 0.0f) {
		strength_reference_.add(db_of(h.frame[Channel::OnsetStrength]), 1.0);
	}
	h.strength_onsets = strength_reference_.weight();
	h.strength_lift_db =
			std::clamp(forte_strength_db - strength_reference_.percentile(loud_percentile), 0.0, max_strength_lift_db);
	return h;
}

} // namespace cadenza::gestures
