#include "core/performance/shared_learning.h"

#include <algorithm>

namespace cadenza::performance {

void SharedLearning::restart(int64_t first) {
	motion_.reset();
	failure_.clear();
	first_ = next_ = first;
	kept_[static_cast<size_t>(std::max<int64_t>(first, 0) % kept_frames)] = {};
}

const gestures::LearnedStep *SharedLearning::kept(int64_t index) const {
	// Frames have no negative index; a motion kept for one would be another's.
	return index >= 0 && index < next_ && index >= next_ - kept_frames
				   ? &kept_[static_cast<size_t>(index % kept_frames)]
				   : nullptr;
}

const gestures::LearnedStep *SharedLearning::make(int64_t index, const gestures::BodyOffsets *taken, double dt) {
	if (index != next_ || index < 0) {
		return nullptr;
	}
	if (taken) {
		motion_.set(*taken);
	}
	gestures::LearnedStep &slot = kept_[static_cast<size_t>(index % kept_frames)];
	slot = motion_.follow(dt);
	++next_;
	return &slot;
}

const gestures::LearnedStep &SharedLearning::oldest() const {
	const int64_t oldest = std::max({first_, next_ - kept_frames, int64_t{0}});
	return kept_[static_cast<size_t>(oldest % kept_frames)];
}

void SharedLearning::tell_failure(const std::string &why) {
	if (failure_.empty()) {
		failure_ = why; // once, when the model fails: a report, not the per-frame path
	}
}

} // namespace cadenza::performance
