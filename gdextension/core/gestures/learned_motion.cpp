#include "core/gestures/learned_motion.h"

#include <algorithm>
#include <cmath>

namespace cadenza::gestures {

void LearnedMotion::reset() {
	step_ = {};
	learned_ = {};
	smoothing_.reset();
	seconds_ = 0.0;
}

void LearnedMotion::set(const BodyOffsets &learned) {
	learned_ = learned;
	if (!step_.heard) {
		step_.posture = learned; // the model's first pose is its posture: no jump in
		step_.heard = true;
	}
}

const LearnedStep &LearnedMotion::follow(double dt) {
	if (!step_.heard) {
		return step_; // before, every learned value is 0 and stays so
	}
	// Over the model's first seconds the posture is the mean of all it has given, so a model that
	// settles into its pose over a few frames is not taken as moving away from it.
	seconds_ += dt;
	const double memory = std::clamp(seconds_, dt, learned_posture_seconds);
	const auto follow = static_cast<float>(1.0 - std::exp(-dt / memory));
	BodyOffsets towards = learned_;
	towards.add(step_.posture, -1.0f);
	step_.posture.add(towards, follow);
	for (size_t j = 0; j < step_.motion.rotation.size(); ++j) {
		const Vec3 motion = learned_.rotation[j] - step_.posture.rotation[j];
		step_.motion.rotation[j] = {static_cast<float>(smoothing_.step(3 * j, motion.x, dt)),
				static_cast<float>(smoothing_.step(3 * j + 1, motion.y, dt)),
				static_cast<float>(smoothing_.step(3 * j + 2, motion.z, dt))};
	}
	return step_;
}

void LearnedMotion::resume(const LearnedStep &step) {
	step_ = step;
	learned_ = step.posture;
	learned_.add(step.motion, 1.0f);
	for (size_t j = 0; j < step.motion.rotation.size(); ++j) {
		smoothing_.hold(3 * j, step.motion.rotation[j].x);
		smoothing_.hold(3 * j + 1, step.motion.rotation[j].y);
		smoothing_.hold(3 * j + 2, step.motion.rotation[j].z);
	}
	seconds_ = learned_posture_seconds; // a resumed posture has been heard for long enough
}

} // namespace cadenza::gestures
