// Note pulse: the upper body rocks forward and back with the notes, one stroke per note, each note
// sending it the other way, so it turns, and is still for an instant, on the note: a player's body
// keeps time with what is played, not with a beat the music may not state. When it turns and how
// long each stroke lasts is StrokeGrouping's and StrokeLength's (stroke_timing.h); the stroke's
// shape is StrokeCurve's (stroke_curve.h); its size follows the note's strength and the level.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"
#include "core/gestures/stroke_curve.h"
#include "core/gestures/stroke_timing.h"

namespace cadenza::gestures {

class NotePulse {
public:
	// Writes the rock into `out`: Spine, Chest and UpperChest pitch, positive forward.
	void step(const MusicState &music, const PulseParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = NotePulse{}; }

	// A note's stroke is this share of a full one at strength 0, growing with the note's strength
	// to 1: loud notes move the body more than soft ones, whatever their number, and a soft one
	// still turns it visibly.
	static constexpr double softest_stroke = 0.3;

private:
	// How far the note on this frame sends the body, 0..1 of half the depth.
	static double stroke_size(const MusicState &music);

	StrokeGrouping grouping_;
	StrokeLength length_;
	StrokeCurve curve_; // -1..1 of half the depth
	double side_ = 1.0; // which way the next note sends the body
};

} // namespace cadenza::gestures
