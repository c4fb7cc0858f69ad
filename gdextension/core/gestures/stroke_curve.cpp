#include "core/gestures/stroke_curve.h"

namespace cadenza::gestures {

StrokeCurve::State StrokeCurve::at(double elapsed) const {
	if (elapsed >= duration_) {
		return {to_, 0.0};
	}
	// Cubic Hermite from (position, velocity) at the turn to (to_, 0): velocity is continuous
	// through every turn, and a stroke that starts at rest is symmetric about its middle.
	const double s = elapsed / duration_, s2 = s * s, s3 = s2 * s;
	const double start_slope = from_.velocity * duration_;
	const double position = (2.0 * s3 - 3.0 * s2 + 1.0) * from_.position + (s3 - 2.0 * s2 + s) * start_slope +
							(3.0 * s2 - 2.0 * s3) * to_;
	const double slope = (6.0 * s2 - 6.0 * s) * from_.position + (3.0 * s2 - 4.0 * s + 1.0) * start_slope +
						 (6.0 * s - 6.0 * s2) * to_;
	return {position, slope / duration_};
}

void StrokeCurve::start(double to, double seconds) {
	from_ = at(elapsed_);
	to_ = to;
	duration_ = seconds;
	elapsed_ = 0.0;
}

} // namespace cadenza::gestures
