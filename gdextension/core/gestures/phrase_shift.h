// Phrase-start posture shift: when the music starts again after a silence, or an onset much
// stronger than the ones before marks a new phrase, the body settles into a new posture (a lean,
// a turn, a head tilt), chosen from a seeded sequence so the same music gives the same postures.
// While the music rests (MusicState::resting) the body relaxes to neutral, and a phrase that plays on
// after the rest takes its posture up again; in a long silence the posture is let go. A rest counts
// from the sound, a phrase's silence from the slower envelope: music after a rest that the envelope
// was silent for `silence_seconds` of is a new phrase, with a new posture.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

#include <array>
#include <cstdint>

namespace cadenza::gestures {

class PhraseShift {
public:
	void step(const MusicState &music, const PhraseParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = PhraseShift{}; }
	// True on the step a phrase started.
	bool started() const { return started_; }
	int phrase_count() const { return phrases_; }

private:
	double quiet_seconds_ = 0.0;
	double silence_before_ = 1e9; // of the silence before the current sound; the start counts as one
	bool started_ = false;
	int phrases_ = 0;
	double onset_peak_ = 0.0;			  // recent onset strength, decaying, to judge "much stronger"
	std::array<float, 3> target_{};		  // lean forward, turn left, head tilt right: -1..1
	std::array<DampedSpring, 3> posture_; // followed over settle_seconds
};

} // namespace cadenza::gestures
