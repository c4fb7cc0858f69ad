// Pitch following: head and shoulders rise with the melody and sink with it, relative to the notes
// just before, not to an absolute pitch (thesis 2.1.3: Nymoen et al., Kelkar and Jensenius), so a
// bass line and a soprano line move a body alike.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

namespace cadenza::gestures {

class PitchFollow {
public:
	void step(const MusicState &music, const PitchFollowParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = PitchFollow{}; }

private:
	double recent_pitch_ = 0.0; // mean of the voiced pitch over about memory_seconds
	bool heard_ = false;
	DampedSpring height_{0.3};
};

} // namespace cadenza::gestures
