#include "core/gestures/head_bob.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace cadenza;
using features::Channel;
using gestures::Joint;

namespace {

// Head pitch (head and neck together) per frame, with only the head bob.
std::vector<float> nod_to(const std::vector<features::Frame> &frames, gestures::HeadBobParameters parameters = {},
		gestures::DynamicsParameters dynamics = {}) {
	gestures::MusicState music;
	gestures::HeadBob bob;
	std::vector<float> pitch;
	const double dt = frames.size() > 1 ? frames[1].time - frames[0].time : 0.01;
	for (const features::Frame &frame : frames) {
		music.update(frame, dynamics, dt);
		gestures::BodyOffsets out;
		bob.step(music, parameters, dt, out);
		pitch.push_back(out[Joint::Head].x + out[Joint::Neck].x);
	}
	return pitch;
}

} // namespace

// The nod's still point, its bottom, is what reads as the body's beat (issue 13's beat alignment
// counts the motion's speed minima): it must land on the beat, not pass through it at full speed.
TEST_CASE("on a click track the nod is deepest within 40 ms before each detected beat") {
	for (const double bpm : {90.0, 140.0}) {
		const auto frames = test::analyse(test::click_track(bpm, 30.0));
		const auto pitch = nod_to(frames);
		const double period = 60.0 / bpm;
		int beats = 0, landed = 0;
		for (const features::Frame &beat : frames) {
			const double t = beat.time;
			if (beat[Channel::Beat] == 0.0f || t < 6.0 || t > 29.0 - period) {
				continue; // the first beats lock the clock
			}
			// The deepest point of the nod within half a beat of this one.
			double deepest = -1e9, when = 0.0;
			for (size_t k = 0; k < frames.size(); ++k) {
				if (std::abs(frames[k].time - t) <= period / 2 && pitch[k] > deepest) {
					deepest = pitch[k];
					when = frames[k].time;
				}
			}
			++beats;
			landed += when >= t - 0.040 && when <= t;
		}
		INFO(bpm << " BPM: " << landed << " of " << beats << " beats");
		CHECK(beats >= static_cast<int>(20.0 / period));
		CHECK(landed >= 0.9 * beats);
	}
}

TEST_CASE("silence leaves the head still") {
	const auto frames = test::analyse(std::vector<float>(test::test_sample_rate * 5, 0.0f), 60);
	for (const float p : nod_to(frames)) {
		CHECK(p == 0.0f);
	}
}

TEST_CASE("the nod deepens with loudness and never exceeds its depth") {
	auto peak = [](const std::vector<float> &pitch) {
		float most = 0.0f;
		for (size_t k = pitch.size() / 2; k < pitch.size(); ++k) {
			most = std::max(most, pitch[k]);
		}
		return most;
	};
	// In dBFS: relative dynamics (the default) lifts the quiet clicks to the loud ones' level.
	gestures::DynamicsParameters absolute;
	absolute.relative = 0.0f;
	const float quiet = peak(nod_to(test::analyse(test::click_track(120.0, 15.0, 0.05f)), {}, absolute));
	const float loud = peak(nod_to(test::analyse(test::click_track(120.0, 15.0)), {}, absolute));
	CHECK(quiet > 0.0f);
	CHECK(loud > 2.0f * quiet);
	CHECK(loud <= 6.0f * std::numbers::pi_v<float> / 180.0f + 1e-6f);
}

TEST_CASE("lead_seconds moves the nod earlier") {
	const auto frames = test::analyse(test::click_track(100.0, 20.0));
	gestures::HeadBobParameters early;
	early.lead_seconds = 0.08f;
	const auto on_time = nod_to(frames), ahead = nod_to(frames, early);
	// Cross-correlate the two over the last 10 s: the best lag is the difference of the leads.
	int best_lag = 0;
	double best = -1e30;
	for (int lag = 0; lag <= 12; ++lag) {
		double sum = 0.0;
		for (size_t k = frames.size() / 2; k + 12 < frames.size(); ++k) {
			sum += ahead[k] * on_time[k + static_cast<size_t>(lag)];
		}
		if (sum > best) {
			best = sum;
			best_lag = lag;
		}
	}
	CHECK(best_lag == doctest::Approx(6.5).epsilon(0.25)); // 65 ms at 100 frames/s
}
