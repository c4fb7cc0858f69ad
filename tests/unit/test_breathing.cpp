#include "core/gestures/breathing.h"

#include <doctest/doctest.h>

#include <numbers>
#include <vector>

using namespace cadenza::gestures;

namespace {
std::vector<float> breathe_for(Breathing &breathing, const BreathingParameters &parameters, double seconds, double dt) {
	std::vector<float> rise;
	for (double t = 0.0; t <= seconds + 1e-9; t += dt) {
		rise.push_back(breathing.step(parameters, dt));
	}
	return rise;
}
} // namespace

TEST_CASE("breathing starts breathed out, peaks at the set depth half a breath later, and repeats") {
	const BreathingParameters parameters{3.0f, 15.0f}; // one breath every 4 s
	Breathing breathing;
	const auto rise = breathe_for(breathing, parameters, 10.0, 0.01);
	const double peak = 3.0 * std::numbers::pi / 180.0;
	CHECK(rise[0] == 0.0f);
	CHECK(rise[200] == doctest::Approx(peak));
	CHECK(rise[400] == doctest::Approx(0.0).epsilon(1e-5));
	CHECK(rise[130] == doctest::Approx(rise[530]).epsilon(1e-4));
	for (const float r : rise) {
		CHECK(r >= 0.0f);
		CHECK(r <= doctest::Approx(peak));
	}
}

TEST_CASE("changing the rate changes the speed of breathing, not where the chest is") {
	Breathing breathing;
	BreathingParameters parameters{2.0f, 14.0f};
	breathe_for(breathing, parameters, 3.0, 0.01);
	const float before = breathing.step(parameters, 0.01);
	parameters.breaths_per_minute = 30.0f;
	const float after = breathing.step(parameters, 0.01);
	CHECK(std::abs(after - before) < 0.002f);
}

TEST_CASE("zero depth means no breathing motion") {
	Breathing breathing;
	for (const float r : breathe_for(breathing, {0.0f, 14.0f}, 5.0, 0.25)) {
		CHECK(r == 0.0f);
	}
}

TEST_CASE("a breath lifts the chest back and the shoulders up, and keeps the head level") {
	BodyOffsets out;
	Breathing::apply(0.1f, out);
	CHECK(out[Joint::Chest].x < 0.0f);
	CHECK(out[Joint::LeftShoulder].z > 0.0f);
	CHECK(out[Joint::RightShoulder].z < 0.0f);
	const float spine_total = out[Joint::Chest].x + out[Joint::UpperChest].x + out[Joint::Neck].x;
	CHECK(spine_total == doctest::Approx(0.0f));
}
