// Note pulse: the upper body rocks forward and back with the notes, one stroke per note: each note
// sends it the other way, so it turns, and is still for an instant, on the note. A player's body
// keeps time with what is played, not with a beat the music may not state: the turn is where a
// watcher sees the note land, and it needs no tempo. Notes closer than `shortest_stroke_seconds`
// to the last turn ride on its stroke, so fast runs give a steady rock rather than a tremor; the
// stroke's size follows the note's strength and the level.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

namespace cadenza::gestures {

class NotePulse {
public:
	// Writes the rock into `out`: Spine, Chest and UpperChest pitch, positive forward.
	void step(const MusicState &music, const PulseParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = NotePulse{}; }

	static constexpr double shortest_stroke_seconds = 0.25, longest_stroke_seconds = 1.5;

private:
	DampedSpring lean_{0.3};
	double side_ = 1.0;							  // which way the next note sends the body
	double target_ = 0.0;						  // where the latest note sent the body, -1..1 of half the depth
	double since_turn_ = shortest_stroke_seconds; // seconds since the latest turn
	double stroke_seconds_ = 0.5;				  // the notes' recent spacing, smoothed
};

} // namespace cadenza::gestures
