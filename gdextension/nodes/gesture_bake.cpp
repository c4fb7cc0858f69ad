#include "nodes/gesture_bake.h"

#include "binding/errors.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace cadenza {

void GestureBake::bind_members(gd::ClassBinder<GestureBake> &b) {
	using Self = GestureBake;
	b.method("process", &Self::process, {"max_msec"}, {gd::Variant(10.0)});
	b.method("finish", &Self::finish);
	b.method("is_finished", &Self::is_finished);
	b.method("get_progress", &Self::get_progress);
	b.method("get_animation", &Self::get_animation);
}

void GestureBake::start(Setup setup) {
	retarget_.bind(setup.skeleton, setup.bone_map);
	fps_ = setup.fps;
	double length = setup.length_seconds;
	if (setup.stream.is_valid()) {
		auto analysis = std::make_unique<StreamAnalysis>(
				setup.stream, setup.frame_rate, static_cast<double>(gd::AudioServer::singleton().get_mix_rate()));
		analysis_ = analysis.get();
		length = analysis->length_seconds();
		source_ = std::move(analysis);
	} else {
		source_ = std::make_unique<performance::FrameList>(std::move(setup.frames));
	}
	stepper_ = std::make_unique<performance::PerformanceStepper>(setup.frame_rate, setup.profile);
	stepper_->set_length(length);
	stepper_->set_model(std::move(setup.model)); // in step: a bake does not depend on thread timing

	animation_ = gd::create_ref<gd::Animation>();
	animation_->set_length(static_cast<float>(length));
	// Paths from the skeleton's scene root, as an AnimationPlayer there resolves them.
	const gd::Skeleton3D &skeleton = setup.skeleton;
	const gd::Node owner = skeleton.get_owner();
	const std::string skeleton_path = owner ? owner.get_path_to(skeleton).to_string().utf8() : ".";
	auto add_track = [&](gd::Animation::TrackType type, int32_t bone) {
		const int64_t track = animation_->add_track(type);
		animation_->track_set_path(
				track, gd::NodePath(gd::String(skeleton_path + ":" + skeleton.get_bone_name(bone).utf8())));
		return track;
	};
	for (size_t j = 0; j < tracks_.size(); ++j) {
		const int32_t bone = retarget_.bone(static_cast<body::Joint>(j));
		tracks_[j] = bone >= 0 ? add_track(gd::Animation::TYPE_ROTATION_3D, bone) : -1;
	}
	const int32_t hips = retarget_.bone(body::Joint::Hips);
	hips_position_track_ = hips >= 0 ? add_track(gd::Animation::TYPE_POSITION_3D, hips) : -1;
	keys_ = static_cast<int64_t>(std::floor(length * static_cast<double>(fps_))) + 1;
	finished_ = false;
}

bool GestureBake::process(double max_msec) {
	if (finished_) {
		return true;
	}
	const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(max_msec);
	while (next_key_ < keys_) {
		stepper_->advance_to(static_cast<double>(next_key_) / static_cast<double>(fps_), *source_);
		if (!stepper_->caught_up()) {
			return false; // the frames up to this key are not all analysed yet
		}
		add_key();
		if (std::chrono::steady_clock::now() > deadline) {
			return false;
		}
	}
	if (analysis_) {
		analysis_->wait();
		if (!analysis_->error().empty()) {
			GD_ERROR("MusicGestureModifier3D bake: " + analysis_->error());
			animation_ = {};
		}
	}
	finished_ = true;
	return true;
}

void GestureBake::finish() {
	// The frames analysed so far are stepped (the model's steps with them) while the analysis goes
	// on, on its own threads, rather than after it.
	constexpr auto analysis_poll = std::chrono::milliseconds(1);
	while (analysis_ && !analysis_->finished()) {
		if (process(std::numeric_limits<double>::infinity())) {
			return;
		}
		std::this_thread::sleep_for(analysis_poll);
	}
	if (analysis_) {
		analysis_->wait();
	}
	process(std::numeric_limits<double>::infinity());
}

void GestureBake::add_key() {
	const double t = static_cast<double>(next_key_) / static_cast<double>(fps_);
	const gestures::BodyOffsets offsets = stepper_->pose();
	for (size_t j = 0; j < tracks_.size(); ++j) {
		if (tracks_[j] >= 0) {
			animation_->rotation_track_insert_key(
					tracks_[j], t, retarget_.rest_rotation_with(static_cast<body::Joint>(j), offsets));
		}
	}
	if (hips_position_track_ >= 0) {
		animation_->position_track_insert_key(hips_position_track_, t, retarget_.rest_position_with(offsets));
	}
	++next_key_;
}

double GestureBake::get_progress() const {
	return keys_ > 0 ? static_cast<double>(next_key_) / static_cast<double>(keys_) : (finished_ ? 1.0 : 0.0);
}

gd::Ref<gd::Animation> GestureBake::get_animation() const {
	return finished_ ? animation_ : gd::Ref<gd::Animation>();
}

} // namespace cadenza
