// Shoulder lift on accents: both shoulders lift quickly on an accented beat or a strong onset and
// sink back over `release_seconds`, more for stronger accents and louder music.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

namespace cadenza::gestures {

class AccentShrug {
public:
	void step(const MusicState &music, const ShrugParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = AccentShrug{}; }

private:
	double impulse_ = 0.0;	  // the latest accent's strength, decaying
	DampedSpring lift_{0.12}; // the shoulders' quick rise toward it
};

} // namespace cadenza::gestures
