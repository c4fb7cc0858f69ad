#include "core/gestures/performance_arc.h"

#include <algorithm>

namespace cadenza::gestures {

namespace {
// 0 to 1 with zero slope at both ends.
double smoothstep(double x) {
	x = std::clamp(x, 0.0, 1.0);
	return x * x * (3.0 - 2.0 * x);
}
} // namespace

double PerformanceArc::step(const MusicState &music, const ArcParameters &parameters, double length_seconds) {
	if (!music.playing()) {
		start_time_ = -1.0;
	} else if (start_time_ < 0.0) {
		start_time_ = music.time();
	}
	double arc = 0.0;
	if (start_time_ >= 0.0) {
		const double in =
				parameters.ramp_in_seconds > 0.0 ? (music.time() - start_time_) / parameters.ramp_in_seconds : 1.0;
		const double out = length_seconds > 0.0 && parameters.ramp_out_seconds > 0.0
								   ? (length_seconds - music.time()) / parameters.ramp_out_seconds
								   : 1.0;
		arc = smoothstep(std::min(in, out));
	}
	const double shaped = parameters.start_scale + (1.0 - parameters.start_scale) * arc;
	return 1.0 + parameters.weight * (shaped - 1.0);
}

} // namespace cadenza::gestures
