// Torso sway: the upper body rocks side to side over a whole number of beats (or freely), with an
// amplitude that follows the smoothed level; the head tilts back against it to keep the gaze level.
// It turns back on the beats: at each end of the rock the body is still, and that is on a beat.
// When the music rests (MusicState::resting), the rock stops at its next turn, where it is still, and the body settles
// back to the middle as the level falls, rather than rocking on to no music; it rocks on from there
// on a beat when the music comes back.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

namespace cadenza::gestures {

class TorsoSway {
public:
	void step(const MusicState &music, const SwayParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = TorsoSway{}; }

private:
	// Cycles, continuous; it runs at the beat clock's rate over the period so the sway follows
	// tempo changes without jumps, and a period change changes its speed, not its position.
	double cycles_ = 0.0;
	// The rock stops at the turn `stop_at_` when the music falls silent, and sets off from it again
	// on a turn of the clock (`clock_cycles_`, the clock's beats over the period at the last step).
	bool held_ = false;
	double stop_at_ = 0.0;
	double clock_cycles_ = 0.0;
	DampedSpring amplitude_{1.0};
};

} // namespace cadenza::gestures
