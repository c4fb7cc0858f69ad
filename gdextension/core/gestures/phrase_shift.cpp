#include "core/gestures/phrase_shift.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {
// SplitMix64: a tiny, portable generator, so a seed gives the same postures on every platform.
uint64_t mix(uint64_t x) {
	x += 0x9E3779B97F4A7C15ull;
	x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
	x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
	return x ^ (x >> 31);
}

// Uniform in [-1, 1), from the seed, the phrase number and which of the posture's parts.
float draw(float seed, int phrase, int part) {
	const uint64_t bits = mix(mix(static_cast<uint64_t>(seed)) ^ mix((static_cast<uint64_t>(phrase) << 2) | part));
	return static_cast<float>(bits >> 40) / static_cast<float>(1ull << 23) - 1.0f;
}

constexpr double onset_memory_seconds = 4.0;
} // namespace

void PhraseShift::step(const MusicState &music, const PhraseParameters &parameters, double dt, BodyOffsets &out) {
	using features::Channel;
	const features::Frame &frame = music.frame();
	const bool onset = frame[Channel::Onset] > 0.0f;
	const double strength = music.onset_strength();
	// The level rises a frame or two before the onset is flagged, so the silence is remembered
	// until the first onset of the sound that ended it.
	if (music.instant_level() > 0.0) {
		if (quiet_seconds_ > 0.0) {
			silence_before_ = quiet_seconds_;
		}
		quiet_seconds_ = 0.0;
	} else {
		quiet_seconds_ += dt;
	}
	const bool after_silence = onset && silence_before_ >= parameters.silence_seconds;
	const bool accented = onset && strength >= parameters.onset_strength && strength > 1.5 * onset_peak_;
	started_ = after_silence || accented;
	if (onset) {
		silence_before_ = 0.0;
	}
	onset_peak_ = std::max(onset ? strength : 0.0, onset_peak_ * std::exp(-dt / onset_memory_seconds));
	if (started_) {
		++phrases_;
		for (int part = 0; part < 3; ++part) {
			target_[static_cast<size_t>(part)] = draw(parameters.seed, phrases_, part);
		}
	} else if (quiet_seconds_ >= parameters.silence_seconds) {
		target_ = {};
	}
	const auto amplitude = parameters.amplitude_degrees * std::numbers::pi_v<float> / 180.0f;
	std::array<float, 3> posture{};
	for (size_t i = 0; i < posture.size(); ++i) {
		posture_[i].set_response(parameters.settle_seconds);
		// While the music rests the body relaxes to its own pose; a phrase that plays on takes its posture up again.
		posture[i] = static_cast<float>(posture_[i].step(music.resting() ? 0.0f : target_[i], dt)) * amplitude;
	}
	out[Joint::Spine] += pitch_forward(0.5f * posture[0]) + turn_left(0.3f * posture[1]);
	out[Joint::Chest] += pitch_forward(0.5f * posture[0]) + turn_left(0.3f * posture[1]);
	out[Joint::Neck] += turn_left(0.4f * posture[1]);
	out[Joint::Head] += tilt_right(posture[2]);
}

} // namespace cadenza::gestures
