// The arc over a performance (thesis 2.1.2): gestures are smaller at its start and end. A scale
// for every gesture but breathing, rising from `start_scale` over the first `ramp_in_seconds` of
// music and, when the performance's length is known (offline, baking), falling back over its last
// `ramp_out_seconds`. A long silence ends a performance; the next sound starts a new one.
#pragma once

#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

namespace cadenza::gestures {

class PerformanceArc {
public:
	// Returns the scale for this step.
	double step(const MusicState &music, const ArcParameters &parameters, double length_seconds);
	void reset() { *this = PerformanceArc{}; }

private:
	double start_time_ = -1.0; // of the current performance; < 0 before it
};

} // namespace cadenza::gestures
