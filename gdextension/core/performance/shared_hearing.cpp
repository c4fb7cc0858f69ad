#include "core/performance/shared_hearing.h"

namespace cadenza::performance {

void SharedHearing::restart(int64_t first) {
	music_.reset();
	heard_.restart(first);
}

const gestures::HeardFrame *SharedHearing::at(int64_t index, const features::Frame &frame, double dt) {
	if (index == heard_.next()) {
		gestures::HeardFrame &heard = heard_.make_next();
		heard = music_.hear(frame, dt);
		return &heard;
	}
	return heard_.kept(index);
}

} // namespace cadenza::performance
