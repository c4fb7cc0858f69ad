// What the gestures know about the music at one step, derived once from the feature frame for all
// of them: the beat clock, a loudness level, how long it has been quiet, and the frame itself.
#pragma once

#include "core/features/beat_clock.h"
#include "core/features/feature_schema.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/loudness_reference.h"

#include <algorithm>
#include <limits>

namespace cadenza::gestures {

class MusicState {
public:
	// Non-finite feature values count as 0.
	void update(const features::Frame &frame, const DynamicsParameters &dynamics, double dt);
	void reset() { *this = MusicState{}; }

	const features::Frame &frame() const { return frame_; }
	const features::BeatClock &clock() const { return clock_; }
	double time() const { return time_; }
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
	// Updates the references and the lifts from this frame, and lifts its onset strengths.
	void follow_dynamics(const DynamicsParameters &dynamics, double dt);

	features::Frame frame_{};
	features::BeatClock clock_;
	DampedSpring level_{0.3};
	double instant_level_ = 0.0;
	bool started_ = false;
	double time_ = 0.0; // of the latest frame: the first frame's time, then counted up by the steps
	double silent_seconds_ = 0.0;
	double quiet_seconds_ = std::numeric_limits<double>::infinity(); // of the frame's sound
	double sound_seconds_ = 0.0;
	bool resting_ = true;
	bool played_ = false;
	LoudnessReference envelope_reference_, strength_reference_;
	double lift_db_ = 0.0, strength_lift_db_ = 0.0, strength_factor_ = 1.0;
	double loud_reference_db_ = LoudnessReference::lowest_db; // the envelope's recent loud percentile
};

// Level of a linear envelope raised by `lift_db`, 0 at or below `quiet_db`, 1 at or above `loud_db`,
// linear in dB between. 0 under LoudnessReference::lowest_db before the lift: no lift makes digital
// silence sound.
double loudness_level(double envelope, const DynamicsParameters &dynamics, double lift_db = 0.0);

} // namespace cadenza::gestures
