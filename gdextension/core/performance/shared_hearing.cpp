#include "core/performance/shared_hearing.h"

namespace cadenza::performance {

void SharedHearing::restart(int64_t first) {
	music_.reset();
	first_ = next_ = first;
}

const gestures::HeardFrame *SharedHearing::at(int64_t index, const features::Frame &frame, double dt) {
	if (index < 0) {
		return nullptr; // frames have no negative index; a hearing kept for one would be another's
	}
	gestures::HeardFrame &slot = kept_[static_cast<size_t>(index % kept_frames)];
	if (index == next_) {
		slot = music_.hear(frame, dt);
		++next_;
		return &slot;
	}
	return index < next_ && index >= next_ - kept_frames ? &slot : nullptr;
}

} // namespace cadenza::performance
