// Music for the gesture tests, analysed by the real feature engine.
#pragma once

#include "core/features/audio_analyzer.h"
#include "core/gestures/gesture_engine.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace cadenza::test {

inline constexpr int64_t test_sample_rate = 44100;

// A click track: a 20 ms decaying noise burst on every beat, over a quiet noise floor, `gain` loud.
inline std::vector<float> click_track(double bpm, double seconds, float gain = 1.0f) {
	// Gaussian noise by Box-Muller from mt19937's own output, which the standard fixes (its
	// distributions it does not): the same clicks with libc++ and libstdc++.
	std::mt19937 rng(7);
	auto noise = [&rng] {
		const double u1 = (static_cast<double>(rng()) + 0.5) / 4294967296.0;
		const double u2 = static_cast<double>(rng()) / 4294967296.0;
		return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2));
	};
	std::vector<float> out(static_cast<size_t>(seconds * test_sample_rate));
	const double period = 60.0 / bpm * test_sample_rate;
	for (size_t i = 0; i < out.size(); ++i) {
		const double since = std::fmod(static_cast<double>(i), period);
		const float burst = since < 0.02 * test_sample_rate
									? 0.6f * std::exp(-static_cast<float>(since) / (0.004f * test_sample_rate))
									: 0.0f;
		out[i] = gain * (burst + 0.001f) * noise();
	}
	return out;
}

// A sine tone gliding from `from_note` to `to_note` (MIDI numbers), `gain` loud.
inline std::vector<float> tone(double from_note, double to_note, double seconds, float gain = 0.3f) {
	std::vector<float> out(static_cast<size_t>(seconds * test_sample_rate));
	double phase = 0.0;
	for (size_t i = 0; i < out.size(); ++i) {
		const double note =
				from_note + (to_note - from_note) * static_cast<double>(i) / static_cast<double>(out.size());
		phase += 440.0 * std::pow(2.0, (note - 69.0) / 12.0) / test_sample_rate;
		out[i] = gain * static_cast<float>(std::sin(2.0 * std::numbers::pi * phase));
	}
	return out;
}

inline std::vector<features::Frame> analyse(const std::vector<float> &audio, int64_t fps = 100) {
	std::string error;
	auto analyzer = features::AudioAnalyzer::create({test_sample_rate, fps, features::DeltaMode::Causal}, &error);
	REQUIRE(analyzer);
	std::vector<features::Frame> frames;
	auto keep = [&](const features::Frame &f) { frames.push_back(f); };
	analyzer->push(audio.data(), static_cast<int64_t>(audio.size()), 1, keep);
	analyzer->flush(keep);
	return frames;
}

// Each frame's mean angular speed over every joint, radians per second, of the procedural gestures
// stepping through `frames` at `fps`.
inline std::vector<double> mean_joint_speeds(
		const std::vector<features::Frame> &frames, const gestures::GestureProfile &profile, double fps = 100.0) {
	gestures::GestureEngine engine(fps, profile);
	std::vector<double> out;
	gestures::BodyOffsets previous;
	for (size_t k = 0; k < frames.size(); ++k) {
		engine.step(frames[k]);
		double sum = 0.0;
		for (size_t j = 0; j < previous.rotation.size(); ++j) {
			sum += (engine.offsets().rotation[j] - previous.rotation[j]).length() * fps;
		}
		out.push_back(k == 0 ? 0.0 : sum / static_cast<double>(previous.rotation.size()));
		previous = engine.offsets();
	}
	return out;
}

} // namespace cadenza::test
