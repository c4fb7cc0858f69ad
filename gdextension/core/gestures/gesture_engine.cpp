#include "core/gestures/gesture_engine.h"

#include "core/gestures/breathing.h"

#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {

constexpr float degrees(float d) {
	return d * std::numbers::pi_v<float> / 180.0f;
}

// Smoothly saturates `v`'s length at `limit`: nearly linear well below it, never beyond it.
Vec3 soft_limit(Vec3 v, float limit) {
	const float length = v.length();
	return length > 0.0f ? v * (limit * std::tanh(length / limit) / length) : v;
}

} // namespace

float joint_limit(Joint joint) {
	switch (joint) {
		case Joint::Hips:
			return degrees(10.0f);
		case Joint::Spine:
		case Joint::Chest:
		case Joint::UpperChest:
			return degrees(12.0f);
		case Joint::Neck:
			return degrees(20.0f);
		case Joint::Head:
			return degrees(30.0f);
		case Joint::LeftShoulder:
		case Joint::RightShoulder:
			return degrees(15.0f);
		default:
			return degrees(20.0f);
	}
}

GestureEngine::GestureEngine(double frame_rate, const GestureProfile &profile) : frame_rate_(frame_rate) {
	set_profile(profile);
	reset();
}

void GestureEngine::set_profile(const GestureProfile &profile) {
	profile_ = profile;
	clamp_profile(profile_);
}

void GestureEngine::reset() {
	music_.reset();
	head_bob_.reset();
	sway_.reset();
	lift_.reset();
	pitch_follow_.reset();
	phrase_.reset();
	shrug_.reset();
	arc_.reset();
	const auto targets = gain_targets();
	for (size_t i = 0; i < gains_.size(); ++i) {
		gains_[i].reset(targets[i]);
	}
	previous_ = current_ = {};
	previous_time_ = 0.0;
	events_ = {};
}

std::array<double, GestureEngine::GainCount> GestureEngine::gain_targets() const {
	const GestureProfile &p = profile_;
	return {p.head_bob.weight, p.sway.weight, p.lift.weight, p.pitch_follow.weight, p.phrase.weight, p.shrug.weight,
			p.mix.head, p.mix.torso, p.mix.left_arm, p.mix.right_arm, p.mix.expressiveness};
}

void GestureEngine::step(const features::Frame &frame) {
	using features::Channel;
	const double dt = 1.0 / frame_rate_;
	previous_ = current_;
	previous_time_ = music_.time();
	music_.update(frame, profile_.dynamics, dt);

	for (BodyOffsets &part : parts_) {
		part.clear();
	}
	head_bob_.step(music_, profile_.head_bob, dt, parts_[HeadBobGain]);
	sway_.step(music_, profile_.sway, dt, parts_[SwayGain]);
	lift_.step(music_, profile_.lift, dt, parts_[LiftGain]);
	pitch_follow_.step(music_, profile_.pitch_follow, dt, parts_[PitchGain]);
	phrase_.step(music_, profile_.phrase, dt, parts_[PhraseGain]);
	shrug_.step(music_, profile_.shrug, dt, parts_[ShrugGain]);

	auto targets = gain_targets();
	targets[Overall] *= arc_.step(music_, profile_.arc, performance_length_);
	std::array<double, GainCount> gains;
	for (size_t i = 0; i < gains_.size(); ++i) {
		gains_[i].set_response(profile_.mix.response_seconds);
		gains[i] = gains_[i].step(targets[i], dt);
	}
	mix(gains);

	events_.beat = frame[Channel::Beat] > 0.0f;
	events_.beat_strength = events_.beat ? frame[Channel::BeatAccent] : 0.0f;
	events_.onset = frame[Channel::Onset] > 0.0f;
	events_.onset_strength = events_.onset ? frame[Channel::OnsetStrength] : 0.0f;
	events_.phrase_started = phrase_.started();
}

void GestureEngine::mix(const std::array<double, GainCount> &gains) {
	BodyOffsets gestures;
	for (size_t p = 0; p < parts_.size(); ++p) {
		gestures.add(parts_[p], static_cast<float>(gains[p]));
	}
	const std::array<double, 4> masks = {gains[TorsoMask], gains[HeadMask], gains[LeftArmMask], gains[RightArmMask]};
	current_ = {};
	for (size_t j = 0; j < current_.rotation.size(); ++j) {
		const auto region = static_cast<size_t>(body::joints()[j].region);
		current_.rotation[j] = gestures.rotation[j] * static_cast<float>(masks[region] * gains[Overall]);
	}
	current_.root_position = gestures.root_position * static_cast<float>(masks[0] * gains[Overall]);
	breathe(profile_.breathing, music_.time(), current_);
	for (size_t j = 0; j < current_.rotation.size(); ++j) {
		current_.rotation[j] = soft_limit(current_.rotation[j], joint_limit(static_cast<Joint>(j)));
	}
	current_.root_position = soft_limit(current_.root_position, root_position_limit);
}

BodyOffsets GestureEngine::offsets_at(double seconds) const {
	const double span = music_.time() - previous_time_;
	if (span <= 0.0 || seconds >= music_.time()) {
		return current_;
	}
	const auto t = static_cast<float>(std::max(0.0, (seconds - previous_time_) / span));
	BodyOffsets out;
	for (size_t j = 0; j < out.rotation.size(); ++j) {
		out.rotation[j] = lerp(previous_.rotation[j], current_.rotation[j], t);
	}
	out.root_position = lerp(previous_.root_position, current_.root_position, t);
	return out;
}

} // namespace cadenza::gestures
