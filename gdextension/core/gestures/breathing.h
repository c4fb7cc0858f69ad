// Breathing idle: the slow chest rise that keeps a character alive in silence or with every
// gesture off. Its phase advances with time at the set rate, so changing the rate changes the
// speed of breathing, never its position.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/gesture_profile.h"

namespace cadenza::gestures {

class Breathing {
public:
	// Advances `dt` seconds; returns how far the chest has risen, radians, from 0 (breathed out)
	// to depth_degrees, starting breathed out.
	float step(const BreathingParameters &parameters, double dt);
	// Writes a rise into `out`: the chest and upper chest lean back as they rise, the shoulders
	// lift a little with them and the neck keeps the head level.
	static void apply(float rise, BodyOffsets &out);
	void reset() { *this = Breathing{}; }

private:
	bool started_ = false;
	double breaths_ = 0.0;
};

} // namespace cadenza::gestures
