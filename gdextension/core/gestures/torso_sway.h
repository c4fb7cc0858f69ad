// Torso sway: the upper body rocks side to side over a whole number of beats (or freely), with an
// amplitude that follows the smoothed level; the head tilts back against it to keep the gaze level.
// It turns back on the beats: at each end of the rock the body is still, and that is on a beat.
// When the music rests (MusicState::resting), the rock stops at its next turn, where it is still,
// and the body settles back to the middle as the level falls, rather than rocking on to no music;
// when the music comes back it rocks on from that turn once the clock reaches the same turn of the
// bar, on a beat.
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
	// The rock stops at the turn `stop_at_` when the music rests, and sets off from it again when the
	// clock passes the same turn of the bar: the clock's beats and period at the last step (period 0
	// when it was not on the beats) tell when.
	bool held_ = false;
	double stop_at_ = 0.0;
	double previous_beats_ = 0.0;
	float previous_period_ = 0.0f;
	DampedSpring amplitude_{1.0};
};

} // namespace cadenza::gestures
