// Head bob: a nod into every beat. The head reaches the bottom of the nod, and stops there,
// `lead_seconds` before the beat, as a player's does, rather than reacting after it; depth follows
// the beat's accent and the level. No nod begins once the music rests (MusicState::resting): the
// nod under way ends and the head stays still, rather than nodding on to a beat nobody plays.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

#include <limits>

namespace cadenza::gestures {

class HeadBob {
public:
	// Writes the nod into `out`: Head and Neck pitch, positive forward.
	void step(const MusicState &music, const HeadBobParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = HeadBob{}; }

private:
	DampedSpring depth_{0.5};
	DampedSpring tempo_{1.0}; // beats per second, smoothed
	double accent_ = 0.0;	  // of the latest beat, held until the next
	// Which nod the clock is in (the beat it leads into, counted from the first), and whether it
	// began while the music played; -inf before the first step.
	double nod_ = -std::numeric_limits<double>::infinity();
	bool nodding_ = false;
};

} // namespace cadenza::gestures
