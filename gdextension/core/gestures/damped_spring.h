// Critically damped smoothing: follows a target with no overshoot and continuous position and
// velocity, even when the target jumps (a feature changes, a slider is dragged). The update is the
// exact solution for a target held over the step, so ten steps of 10 ms land where one of 100 ms
// does: the motion does not depend on the frame rate.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

namespace cadenza::gestures {

// One step of a critically damped spring at `omega` (0: follows at once) from `value` and
// `velocity` towards `target` held over `dt`; `decay` is kept for `decay_dt`, the step it was made
// for, so a fixed step computes it once.
inline double step_spring(
		double &value, double &velocity, double target, double omega, double dt, double &decay_dt, double &decay) {
	if (omega == 0.0 || dt <= 0.0) {
		if (omega == 0.0) {
			velocity = dt > 0.0 ? (target - value) / dt : 0.0;
			value = target;
		}
		return value;
	}
	const double offset = value - target;
	const double slope = velocity + omega * offset;
	if (dt != decay_dt) {
		decay = std::exp(-omega * dt);
		decay_dt = dt;
	}
	value = target + (offset + slope * dt) * decay;
	velocity = (velocity - slope * omega * dt) * decay;
	return value;
}

class DampedSpring {
public:
	// `response_seconds`: about how long it takes to cover most of a jump (the time constant is a
	// quarter of it); 0 follows the target at once.
	explicit DampedSpring(double response_seconds = 0.1) { set_response(response_seconds); }

	void set_response(double response_seconds) {
		const double omega = response_seconds > 0.0 ? 4.0 / response_seconds : 0.0;
		if (omega != omega_) {
			omega_ = omega;
			decay_dt_ = -1.0;
		}
	}
	void reset(double value) {
		value_ = value;
		velocity_ = 0.0;
	}

	double step(double target, double dt) {
		return step_spring(value_, velocity_, target, omega_, dt, decay_dt_, decay_);
	}

	double value() const { return value_; }
	double velocity() const { return velocity_; }

private:
	double omega_ = 0.0;
	double value_ = 0.0;
	double velocity_ = 0.0;
	double decay_dt_ = -1.0; // the step decay_ was computed for; negative: none yet
	double decay_ = 1.0;
};

// `N` springs of one response, each with its own target: DampedSpring's motion, the decay kept once
// for all of them (a character's learned smoothing has 42).
template <size_t N> class DampedSprings {
public:
	explicit DampedSprings(double response_seconds) : omega_(response_seconds > 0.0 ? 4.0 / response_seconds : 0.0) {}

	void reset() {
		values_.fill(0.0);
		velocities_.fill(0.0);
	}

	// Spring `i` at rest at `value`.
	void hold(size_t i, double value) {
		values_[i] = value;
		velocities_[i] = 0.0;
	}
	// Steps spring `i` towards `target`, as DampedSpring::step.
	double step(size_t i, double target, double dt) {
		return step_spring(values_[i], velocities_[i], target, omega_, dt, decay_dt_, decay_);
	}

private:
	double omega_;
	double decay_dt_ = -1.0, decay_ = 1.0;
	std::array<double, N> values_{}, velocities_{};
};

} // namespace cadenza::gestures
