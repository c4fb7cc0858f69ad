// Lift on sustained loud notes: while a loud note rings on with no new onset, the player rises and
// leans back, chin up, as clarinettists lift their instrument (thesis 2.1.2); a new note, or the
// music getting quieter, lets the body settle.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

namespace cadenza::gestures {

class SustainLift {
public:
	void step(const MusicState &music, const LiftParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = SustainLift{}; }
	// How lifted, 0..1.
	double amount() const { return lift_.value(); }

private:
	double held_seconds_ = 0.0; // since the last onset, while loud
	DampedSpring lift_{0.8};
};

} // namespace cadenza::gestures
