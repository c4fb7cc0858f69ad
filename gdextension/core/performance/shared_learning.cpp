#include "core/performance/shared_learning.h"

namespace cadenza::performance {

void SharedLearning::restart(int64_t first) {
	motion_.reset();
	failure_.clear();
	made_.restart(first);
}

const gestures::LearnedStep *SharedLearning::make(int64_t index, const gestures::BodyOffsets *taken, double dt) {
	if (index != made_.next()) {
		return nullptr;
	}
	if (taken) {
		motion_.set(*taken);
	}
	gestures::LearnedStep &made = made_.make_next();
	made = motion_.follow(dt);
	return &made;
}

void SharedLearning::tell_failure(const std::string &why) {
	if (failure_.empty()) {
		failure_ = why; // once, when the model fails: a report, not the per-frame path
	}
}

} // namespace cadenza::performance
