#include "core/performance/shared_learning.h"

#include <algorithm>

namespace cadenza::performance {

void SharedLearning::restart(int64_t first) {
	motion_.reset();
	first_ = next_ = first;
	kept_[static_cast<size_t>(std::max<int64_t>(first, 0) % kept_frames)] = {};
}

const gestures::LearnedStep *SharedLearning::at(int64_t index, const gestures::BodyOffsets *taken, double dt) {
	if (index < 0) {
		return nullptr; // frames have no negative index; a motion kept for one would be another's
	}
	gestures::LearnedStep &slot = kept_[static_cast<size_t>(index % kept_frames)];
	if (index == next_) {
		if (taken) {
			motion_.set(*taken);
		}
		slot = motion_.follow(dt);
		++next_;
		return &slot;
	}
	return index < next_ && index >= next_ - kept_frames ? &slot : nullptr;
}

const gestures::LearnedStep &SharedLearning::oldest() const {
	const int64_t oldest = std::max({first_, next_ - kept_frames, int64_t{0}});
	return kept_[static_cast<size_t>(oldest % kept_frames)];
}

} // namespace cadenza::performance
