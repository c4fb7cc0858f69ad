#include "core/gestures/damped_spring.h"

#include <doctest/doctest.h>

#include <cmath>

using cadenza::gestures::DampedSpring;

TEST_CASE("the spring reaches a step target without overshoot") {
	DampedSpring spring(0.2);
	double previous = 0.0;
	for (int i = 0; i < 200; ++i) {
		const double x = spring.step(1.0, 0.005);
		CHECK(x >= previous - 1e-12); // monotone: no overshoot, no ringing
		CHECK(x <= 1.0 + 1e-12);
		previous = x;
	}
	CHECK(spring.value() == doctest::Approx(1.0).epsilon(1e-3));
}

TEST_CASE("the motion does not depend on how time is cut into steps") {
	DampedSpring coarse(0.15), fine(0.15);
	coarse.step(1.0, 0.1);
	for (int i = 0; i < 10; ++i) {
		fine.step(1.0, 0.01);
	}
	CHECK(fine.value() == doctest::Approx(coarse.value()).epsilon(1e-9));
	CHECK(fine.velocity() == doctest::Approx(coarse.velocity()).epsilon(1e-9));
	// And across a target change that falls on a step boundary of both.
	coarse.step(-0.5, 0.07);
	for (int i = 0; i < 7; ++i) {
		fine.step(-0.5, 0.01);
	}
	CHECK(fine.value() == doctest::Approx(coarse.value()).epsilon(1e-9));
}

TEST_CASE("position and velocity stay continuous when the target jumps") {
	DampedSpring spring(0.1);
	for (int i = 0; i < 30; ++i) {
		spring.step(1.0, 1.0 / 60.0);
	}
	const double x = spring.value(), v = spring.velocity();
	spring.step(-3.0, 1e-6); // a huge jump, seen over a tiny step
	CHECK(spring.value() == doctest::Approx(x).epsilon(1e-4));
	CHECK(spring.velocity() == doctest::Approx(v).epsilon(1e-2));
}

TEST_CASE("zero response follows the target at once") {
	DampedSpring spring(0.0);
	CHECK(spring.step(2.5, 0.01) == 2.5);
	CHECK(spring.step(-1.0, 0.01) == -1.0);
}

TEST_CASE("a new response time, or another step, is followed at once") {
	// The decay is kept between steps of one length: a changed response or step must not reuse it.
	DampedSpring kept(0.2), fresh(0.2);
	kept.step(1.0, 0.01);
	kept.set_response(0.5);
	kept.step(1.0, 0.01);
	kept.step(1.0, 0.03);
	DampedSpring reference(0.2);
	reference.step(1.0, 0.01);
	// The same state, stepped by a spring that never kept a decay.
	fresh.step(1.0, 0.01);
	CHECK(fresh.value() == reference.value());
	const double value = reference.value(), velocity = reference.velocity();
	const double omega = 4.0 / 0.5;
	double x = value, v = velocity;
	for (const double dt : {0.01, 0.03}) {
		const double offset = x - 1.0, slope = v + omega * offset, decay = std::exp(-omega * dt);
		x = 1.0 + (offset + slope * dt) * decay;
		v = (v - slope * omega * dt) * decay;
	}
	CHECK(kept.value() == doctest::Approx(x).epsilon(1e-12));
	CHECK(kept.velocity() == doctest::Approx(v).epsilon(1e-12));
}
