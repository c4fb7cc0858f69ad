#include "core/gestures/breathing.h"

#include <doctest/doctest.h>

#include <numbers>

using cadenza::gestures::Breathing;

TEST_CASE("breathing starts at rest, peaks at the set depth half a breath later, and repeats") {
	const Breathing breathing{3.0f, 15.0f}; // one breath every 4 s
	const double peak = 3.0 * std::numbers::pi / 180.0;
	CHECK(breathing.angle(0.0) == doctest::Approx(0.0));
	CHECK(breathing.angle(2.0) == doctest::Approx(peak));
	CHECK(breathing.angle(4.0) == doctest::Approx(0.0).epsilon(1e-6));
	CHECK(breathing.angle(1.3) == doctest::Approx(breathing.angle(5.3)));
	for (double t = 0; t < 10; t += 0.01) {
		CHECK(breathing.angle(t) >= 0.0f);
		CHECK(breathing.angle(t) <= doctest::Approx(peak));
	}
}

TEST_CASE("zero depth means no breathing motion") {
	const Breathing breathing{0.0f, 14.0f};
	for (double t = 0; t < 5; t += 0.25) {
		CHECK(breathing.angle(t) == 0.0f);
	}
}
