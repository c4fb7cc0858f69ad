// One learned motion for every performance of one model stream (the same model, fed the same
// frames from the same first frame): the model's worker already steps such a stream once for all
// of them (model/model_worker.h), and what the mix takes of its predictions (LearnedMotion: the
// posture taken out, the motion smoothed) depends only on them, so a crowd makes it once a frame,
// not once a performer.
//
// As with the hearing (shared_hearing.h), the first performance to reach a frame makes its motion,
// from the prediction it took, and the latest `kept_frames` are kept for the others, which then
// need no prediction: only the one that makes the motion feeds the model and takes from it. One
// further behind goes on by itself from the oldest kept.
#pragma once

#include "core/gestures/learned_motion.h"
#include "core/performance/kept_frames.h"
#include "core/performance/shared_hearing.h"
#include "core/performance/shared_pool.h"

#include <cstdint>
#include <string>

namespace cadenza::performance {

class SharedLearning {
public:
	static constexpr int64_t kept_frames = SharedHearing::kept_frames;

	// Made anew from frame `first`.
	void restart(int64_t first);
	// The learned motion of frame `index` as it was made; null when it is not made yet or no longer
	// kept. Valid until `kept_frames` more frames are made.
	const gestures::LearnedStep *kept(int64_t index) const { return made_.kept(index); }
	// Makes the learned motion of frame `index` if it is the next, `dt` after the one before, from
	// `taken`, the prediction taken for it (null: none came); null when it is not the next.
	const gestures::LearnedStep *make(int64_t index, const gestures::BodyOffsets *taken, double dt);
	// Whether frame `index` is kept, or the next to make.
	bool reaches(int64_t index) const { return made_.reaches(index); }
	// The oldest kept, for a performance left behind to go on from.
	const gestures::LearnedStep &oldest() const { return made_.oldest(); }
	// The one that makes the motion tells why the model failed, for the others, which take no
	// prediction of their own; empty while it works.
	void tell_failure(const std::string &why);
	const std::string &failure() const { return failure_; }

private:
	gestures::LearnedMotion motion_;
	std::string failure_;
	KeptFrames<gestures::LearnedStep, kept_frames> made_;
};

using SharedLearnings = SharedPool<SharedLearning, 8>; // about 93 kB each

// What the node's performances share.
struct CrowdShares {
	SharedHearings hearings;
	SharedLearnings learnings;
};

} // namespace cadenza::performance
