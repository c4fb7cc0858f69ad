// What the gesture mix takes of a learned model's offsets: their motion, not their posture. A
// running mean over `learned_posture_seconds` is taken out, so a model whose resting or average
// pose is not the character's (its silence is a held pose some degrees off) still leaves the
// character in its own pose, and moves it around that. And the motion is smoothed over
// `learned_smoothing_seconds`: a model's frame-to-frame jitter is no gesture, and its many small
// stops would blur the still points where the procedural gestures meet the notes.
//
// It depends only on the predictions taken, step by step, so every character of one model stream
// (the same model, music and first frame) has the same: a crowd makes it once
// (performance/shared_learning.h).
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/damped_spring.h"

namespace cadenza::gestures {

// How long a learned posture must be held to count as posture rather than motion.
inline constexpr double learned_posture_seconds = 3.0;
inline constexpr double learned_smoothing_seconds = 0.8;

// One step's learned motion, and the posture it was taken from.
struct LearnedStep {
	bool heard = false; // a prediction has been taken; before, the motion is 0
	BodyOffsets motion;
	BodyOffsets posture;
};

class LearnedMotion {
public:
	void reset();
	// The latest prediction (offsets from the model's rest pose); held until the next.
	void set(const BodyOffsets &learned);
	// A step of `dt` on: the motion of the latest prediction.
	const LearnedStep &follow(double dt);
	// Goes on from `step`, made elsewhere (a crowd's shared motion): at its posture and motion, at rest.
	void resume(const LearnedStep &step);
	bool heard() const { return step_.heard; }

private:
	LearnedStep step_;
	BodyOffsets learned_;
	DampedSprings<3 * body::joint_count> smoothing_{learned_smoothing_seconds}; // per rotation component
	double seconds_ = 0.0;														// since the first prediction
};

} // namespace cadenza::gestures
