// What the gestures know about the music at one step, derived once from the feature frame for all
// of them: the beat clock, a loudness level, how long it has been quiet, and the frame itself. What
// is heard of the music (HeardMusic: the frame, the clock, the loudness references) a performer
// hears alone, or shares with the crowd that hears the same music from the same frame; what its
// dynamics make of it (the level, the lifts, the rests) is its own.
#pragma once

#include "core/features/beat_clock.h"
#include "core/features/feature_schema.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/heard_music.h"

#include <algorithm>
#include <limits>

namespace cadenza::gestures {

class MusicState {
public:
	// Hears the frame itself. Non-finite feature values count as 0.
	void update(const features::Frame &frame, const DynamicsParameters &dynamics, double dt);
	// Takes what a HeardMusic shared with other performers heard of this step's frame; `heard` must
	// last until the step's gestures have been stepped.
	void follow(const HeardFrame &heard, const DynamicsParameters &dynamics, double dt);
	void reset() { *this = MusicState{}; }

	// The frame, during a step: its onset strength and beat accent as the analysis gave them (the
	// gestures take the lifted ones, onset_strength() and beat_accent()).
	const features::Frame &frame() const { return heard().frame; }
	const features::BeatClock &clock() const { return heard().clock; }
	double time() const { return time_; }
	// The frame's onset strength and beat accent, lifted by relative dynamics (strength_factor()).
	double onset_strength() const { return onset_strength_; }
	double beat_accent() const { return beat_accent_; }
	// 0 (quiet) to 1 (loud), from the envelope, smoothed so gesture sizes do not pulse with notes.
	double level() const { return std::clamp(level_.value(), 0.0, 1.0); }
	// The level without that smoothing, for gestures that react to single notes.
	double instant_level() const { return instant_level_; }
	// Seconds since the music was last above the quiet level; 0 while it plays.
	double silent_seconds() const { return silent_seconds_; }
	// True until the music has been heard, and after a long silence: the performance has not begun.
	bool playing() const { return played_ && silent_seconds_ < 2.0; }
	// True once the sound itself (the frame's RMS, not the slow envelope) has been under the quiet
	// level for a beat and a half (a second with no beat), until a note or sound that lasts: the
	// music has stopped, or rests, and gestures that keep time stop keeping it and the body relaxes
	// to its own pose. A player keeps time through a beat's rest, so a beat of silence is none; a
	// staccato chord every other beat, silent for 1.75 beats between, is one, and the nod and the sway
	// take up the beat again at the next chord.
	bool resting() const { return resting_; }
	// Relative dynamics (DynamicsParameters::relative): the dB added to the envelope before it is
	// mapped to a level, and the factor on onset strengths and beat accents. 0 dB and 1 until the
	// performance has been heard for a while, and in absolute mode.
	double lift_db() const { return lift_db_; }
	double strength_factor() const { return strength_factor_; }

private:
	// Never a pointer to own_: a MusicState moved with its performer would point into the old one.
	const HeardFrame &heard() const { return shared_ ? *shared_ : own_.latest(); }
	// The step's own part, from what was heard.
	void step(const HeardFrame &heard, const DynamicsParameters &dynamics, double dt);
	// The lifts, a step on, from the references heard.
	void follow_dynamics(const HeardFrame &heard, const DynamicsParameters &dynamics, double dt);

	const HeardFrame *shared_ = nullptr; // this step's, from a shared HeardMusic; null: own_'s
	double time_ = 0.0;
	double onset_strength_ = 0.0, beat_accent_ = 0.0;
	DampedSpring level_{0.3};
	double instant_level_ = 0.0;
	double silent_seconds_ = 0.0;
	double quiet_seconds_ = std::numeric_limits<double>::infinity(); // of the frame's sound
	double sound_seconds_ = 0.0;
	bool resting_ = true;
	bool played_ = false;
	bool first_ = true; // before the first step
	double lift_db_ = 0.0, strength_lift_db_ = 0.0, strength_factor_ = 1.0;
	HeardMusic own_; // untouched while the hearing is shared
};

// Level of a linear envelope raised by `lift_db`, 0 at or below `quiet_db`, 1 at or above `loud_db`,
// linear in dB between. 0 under LoudnessReference::lowest_db before the lift: no lift makes digital
// silence sound.
double loudness_level(double envelope, const DynamicsParameters &dynamics, double lift_db = 0.0);

} // namespace cadenza::gestures
