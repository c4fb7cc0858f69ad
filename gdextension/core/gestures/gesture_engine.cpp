#include "core/gestures/gesture_engine.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {

constexpr float degrees(float d) {
	return d * std::numbers::pi_v<float> / 180.0f;
}

// Saturates `v`'s length smoothly at `limit`: unchanged up to half of it, never beyond it, with a
// continuous slope in between so motion through the knee stays smooth.
Vec3 soft_limit(Vec3 v, float limit) {
	const float knee = 0.5f * limit, length = v.length();
	if (length <= knee) {
		return v;
	}
	return v * ((knee + (limit - knee) * std::tanh((length - knee) / (limit - knee))) / length);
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

GestureEngine::GestureEngine(double frame_rate, const GestureProfile &profile) :
		frame_rate_(frame_rate), glides_(profile_fields().size()) {
	set_profile(profile);
	reset();
}

void GestureEngine::set_profile(const GestureProfile &profile) {
	GestureProfile clamped = profile;
	clamp_profile(clamped);
	if (!(clamped == target_)) {
		target_ = clamped;
		gliding_ = true;
	}
}

void GestureEngine::reset() {
	music_.reset();
	head_bob_.reset();
	pulse_.reset();
	sway_.reset();
	lift_.reset();
	pitch_follow_.reset();
	phrase_.reset();
	shrug_.reset();
	breathing_.reset();
	arc_.reset();
	settle_glides();
	arc_scale_.reset(1.0 - target_.arc.weight * (1.0 - target_.arc.start_scale));
	previous_ = current_ = {};
	learned_.reset();
	learned_heard_ = false;
	previous_time_ = 0.0;
	stepped_ = false;
	events_ = {};
}

void GestureEngine::settle_glides() {
	profile_ = target_;
	const auto fields = profile_fields();
	for (size_t i = 0; i < fields.size(); ++i) {
		glides_[i].reset(fields[i].read(target_));
	}
	gliding_ = false;
}

void GestureEngine::glide(double dt) {
	if (!gliding_) {
		return; // every value is its target's: a spring at rest on its target stays there
	}
	const auto fields = profile_fields();
	bool settled = true;
	for (size_t i = 0; i < fields.size(); ++i) {
		const double target = fields[i].read(target_);
		glides_[i].set_response(target_.mix.response_seconds);
		fields[i].value(profile_) = static_cast<float>(glides_[i].step(target, dt));
		settled = settled && std::abs(glides_[i].value() - target) < glide_settled &&
				  std::abs(glides_[i].velocity()) < glide_settled;
	}
	clamp_profile(profile_); // a glide may overshoot a range's end by a hair
	if (settled) {
		settle_glides(); // nearer than a float can tell: the values are their targets
	}
}

void GestureEngine::set_learned(const BodyOffsets &learned) {
	learned_.set(learned);
	learned_heard_ = true;
}

void GestureEngine::resume_learned(const LearnedStep &step) {
	learned_.resume(step);
	learned_heard_ = step.heard;
}

void GestureEngine::step(const features::Frame &frame, const HeardFrame *heard, const LearnedStep *learned) {
	using features::Channel;
	const double dt = 1.0 / frame_rate_;
	if (!learned && learned_heard_) {
		learned = &learned_.follow(dt);
	}
	previous_ = current_;
	const double before = music_.time();
	glide(dt);
	if (heard) {
		music_.follow(*heard, profile_.dynamics, dt);
	} else {
		music_.update(frame, profile_.dynamics, dt);
	}
	previous_time_ = stepped_ ? before : music_.time(); // the first step has none before it
	stepped_ = true;

	// Each primitive's offsets times its weight, summed as they are made: on the stack, not kept
	// (a crowd's characters each touch less memory a step).
	const GestureProfile &p = profile_;
	BodyOffsets gestures;
	const auto add = [&](auto &primitive, const auto &parameters) {
		BodyOffsets part;
		primitive.step(music_, parameters, dt, part);
		gestures.add(part, parameters.weight);
	};
	add(head_bob_, p.head_bob);
	add(pulse_, p.pulse);
	add(sway_, p.sway);
	add(lift_, p.lift);
	add(pitch_follow_, p.pitch_follow);
	add(phrase_, p.phrase);
	add(shrug_, p.shrug);
	if (learned && learned->heard) { // before, the learned motion is 0
		gestures.add(learned->motion, p.mix.learned);
	}
	arc_scale_.set_response(std::max(0.5f, p.mix.response_seconds));
	mix(gestures, arc_scale_.step(arc_.step(music_, p.arc, performance_length_), dt));
	Breathing::apply(breathing_.step(profile_.breathing, dt), current_);
	for (size_t j = 0; j < current_.rotation.size(); ++j) {
		current_.rotation[j] = soft_limit(current_.rotation[j], joint_limit(static_cast<Joint>(j)));
	}
	current_.root_position = soft_limit(current_.root_position, root_position_limit);

	events_.beat = frame[Channel::Beat] > 0.0f;
	events_.beat_strength = events_.beat ? frame[Channel::BeatAccent] : 0.0f;
	events_.onset = frame[Channel::Onset] > 0.0f;
	events_.onset_strength = events_.onset ? frame[Channel::OnsetStrength] : 0.0f;
	events_.phrase_started = phrase_.started();
}

void GestureEngine::mix(const BodyOffsets &gestures, double arc) {
	const GestureProfile &p = profile_;
	// Indexed by body::Region.
	const std::array<float, 4> masks = {p.mix.torso, p.mix.head, p.mix.left_arm, p.mix.right_arm};
	const auto overall = static_cast<float>(p.mix.expressiveness * arc);
	current_ = {};
	for (size_t j = 0; j < current_.rotation.size(); ++j) {
		const auto region = static_cast<size_t>(body::joints()[j].region);
		current_.rotation[j] = gestures.rotation[j] * (masks[region] * overall);
	}
	current_.root_position = gestures.root_position * (masks[0] * overall);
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
