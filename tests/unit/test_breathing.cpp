#include "core/gestures/breathing.h"

#include <doctest/doctest.h>

#include <numbers>

using namespace cadenza::gestures;

TEST_CASE("breathing starts at rest, peaks at the set depth half a breath later, and repeats") {
	const BreathingParameters breathing{3.0f, 15.0f}; // one breath every 4 s
	const double peak = 3.0 * std::numbers::pi / 180.0;
	CHECK(breathing_angle(breathing, 0.0) == doctest::Approx(0.0));
	CHECK(breathing_angle(breathing, 2.0) == doctest::Approx(peak));
	CHECK(breathing_angle(breathing, 4.0) == doctest::Approx(0.0).epsilon(1e-6));
	CHECK(breathing_angle(breathing, 1.3) == doctest::Approx(breathing_angle(breathing, 5.3)));
	for (double t = 0; t < 10; t += 0.01) {
		CHECK(breathing_angle(breathing, t) >= 0.0f);
		CHECK(breathing_angle(breathing, t) <= doctest::Approx(peak));
	}
}

TEST_CASE("zero depth means no breathing motion") {
	const BreathingParameters breathing{0.0f, 14.0f};
	for (double t = 0; t < 5; t += 0.25) {
		CHECK(breathing_angle(breathing, t) == 0.0f);
	}
}
