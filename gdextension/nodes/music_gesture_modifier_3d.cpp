#include "nodes/music_gesture_modifier_3d.h"

#include <algorithm>

namespace cadenza {

namespace {

gd::Quaternion to_godot(Quat q) {
	return {q.x, q.y, q.z, q.w};
}

Quat from_godot(gd::Quaternion q) {
	return {q.x, q.y, q.z, q.w};
}

} // namespace

void MusicGestureModifier3D::bind_members(gd::ClassBinder<MusicGestureModifier3D> &b) {
	using Self = MusicGestureModifier3D;
	b.method("set_expressiveness", &Self::set_expressiveness, {"expressiveness"});
	b.method("get_expressiveness", &Self::get_expressiveness);
	b.method("set_breathing_depth", &Self::set_breathing_depth, {"degrees"});
	b.method("get_breathing_depth", &Self::get_breathing_depth);
	b.method("set_breathing_rate", &Self::set_breathing_rate, {"breaths_per_minute"});
	b.method("get_breathing_rate", &Self::get_breathing_rate);
	b.method("set_bone_map", &Self::set_bone_map, {"bone_map"});
	b.method("get_bone_map", &Self::get_bone_map);
	b.method("get_missing_bones", &Self::get_missing_bones);
	b.method("reset", &Self::reset);
	// Also a plain method, so scripts and tests can read the warnings the editor shows.
	b.method("_get_configuration_warnings", &Self::_get_configuration_warnings);

	b.group("Mix");
	b.property({"expressiveness", gd::PROPERTY_HINT_RANGE, "0,2,0.01"}, "set_expressiveness", "get_expressiveness");
	b.group("Gestures");
	b.subgroup("Breathing", "breathing_");
	b.property({"breathing_depth", gd::PROPERTY_HINT_RANGE, "0,10,0.1,suffix:°"}, "set_breathing_depth",
			"get_breathing_depth");
	b.property({"breathing_rate", gd::PROPERTY_HINT_RANGE, "4,30,0.5,suffix:/min"}, "set_breathing_rate",
			"get_breathing_rate");

	b.group("Body");
	b.property({"bone_map", gd::PROPERTY_HINT_RESOURCE_TYPE}, "set_bone_map", "get_bone_map");

	b.signal(
			"skeleton_bound", {gd::arg<int64_t>("mapped_bone_count"), gd::arg<gd::PackedStringArray>("missing_bones")});

	b.override_virtual<&Self::_get_configuration_warnings>(gd::Node::Virtuals::_get_configuration_warnings);
	b.override_virtual<&Self::_skeleton_changed>(gd::SkeletonModifier3D::Virtuals::_skeleton_changed);
	b.override_virtual<&Self::_process_modification_with_delta>(
			gd::SkeletonModifier3D::Virtuals::_process_modification_with_delta);
}

void MusicGestureModifier3D::set_expressiveness(double value) {
	expressiveness_ = std::clamp(value, 0.0, 2.0);
}

double MusicGestureModifier3D::get_expressiveness() const {
	return expressiveness_;
}

void MusicGestureModifier3D::set_breathing_depth(double degrees) {
	breathing_parameters_.depth_degrees = static_cast<float>(std::clamp(degrees, 0.0, 10.0));
}

double MusicGestureModifier3D::get_breathing_depth() const {
	return breathing_parameters_.depth_degrees;
}

void MusicGestureModifier3D::set_breathing_rate(double breaths_per_minute) {
	breathing_parameters_.breaths_per_minute = static_cast<float>(std::clamp(breaths_per_minute, 4.0, 30.0));
}

double MusicGestureModifier3D::get_breathing_rate() const {
	return breathing_parameters_.breaths_per_minute;
}

void MusicGestureModifier3D::set_bone_map(const gd::Ref<gd::BoneMap> &bone_map) {
	bone_map_ = bone_map;
	bound_skeleton_ = nullptr;
	update_configuration_warnings();
}

gd::Ref<gd::BoneMap> MusicGestureModifier3D::get_bone_map() const {
	return bone_map_;
}

gd::String MusicGestureModifier3D::skeleton_bone_name(const body::JointInfo &joint) const {
	const gd::String canonical(joint.name);
	if (bone_map_.is_valid()) {
		gd::String mapped(bone_map_->get_skeleton_bone_name(gd::StringName(canonical)));
		if (mapped.length() > 0) {
			return mapped;
		}
	}
	return canonical;
}

gd::PackedStringArray MusicGestureModifier3D::get_missing_bones() const {
	gd::PackedStringArray missing;
	// The parent, not get_skeleton(): that is only set once the modifier has processed.
	const auto skeleton = object_cast<gd::Skeleton3D>(get_parent());
	for (const body::JointInfo &joint : body::joints()) {
		if (!skeleton || skeleton.find_bone(skeleton_bone_name(joint)) < 0) {
			missing.push_back(gd::String(joint.name));
		}
	}
	return missing;
}

void MusicGestureModifier3D::reset() {
	breathing_.reset();
	bound_skeleton_ = nullptr;
}

void MusicGestureModifier3D::_notification(int what) {
	if (what == gd::Node::NOTIFICATION_PARENTED || what == gd::Node::NOTIFICATION_UNPARENTED) {
		bound_skeleton_ = nullptr;
		update_configuration_warnings();
	}
}

gd::PackedStringArray MusicGestureModifier3D::_get_configuration_warnings() const {
	gd::PackedStringArray warnings;
	if (!object_cast<gd::Skeleton3D>(get_parent())) {
		warnings.push_back("MusicGestureModifier3D only works as a child of a Skeleton3D.");
		return warnings;
	}
	const gd::PackedStringArray missing = get_missing_bones();
	if (!missing.is_empty()) {
		std::string names;
		for (int64_t i = 0; i < missing.size(); ++i) {
			names += (i ? ", " : "") + missing[i].utf8();
		}
		warnings.push_back(gd::String("The skeleton has no bones for " + names +
									  " (SkeletonProfileHumanoid names, or the names bone_map gives them); gestures on "
									  "them are skipped."));
	}
	return warnings;
}

void MusicGestureModifier3D::_skeleton_changed(gd::Skeleton3D, gd::Skeleton3D) {
	bound_skeleton_ = nullptr;
	update_configuration_warnings();
}

void MusicGestureModifier3D::bind_bones(gd::Skeleton3D skeleton) {
	int64_t mapped = 0;
	for (size_t i = 0; i < body::joints().size(); ++i) {
		bones_[i] = static_cast<int32_t>(skeleton.find_bone(skeleton_bone_name(body::joints()[i])));
		mapped += bones_[i] >= 0;
	}
	bound_skeleton_ = skeleton.ptr();
	bound_bone_count_ = skeleton.get_bone_count();
	emit_signal(gd::detail::intern("skeleton_bound"), mapped, get_missing_bones());
}

void MusicGestureModifier3D::_process_modification_with_delta(double delta) {
	gd::Skeleton3D skeleton = get_skeleton();
	if (!skeleton) {
		return;
	}
	if (skeleton.ptr() != bound_skeleton_ || skeleton.get_bone_count() != bound_bone_count_) {
		bind_bones(skeleton);
	}
	const int32_t chest = bones_[static_cast<size_t>(body::Joint::Chest)];
	if (chest < 0) {
		return;
	}
	const float angle = breathing_.step(breathing_parameters_, delta) * static_cast<float>(expressiveness_);
	const Quat lift = Quat::from_axis_angle({1, 0, 0}, -angle);
	skeleton.set_bone_pose_rotation(chest, to_godot(from_godot(skeleton.get_bone_pose_rotation(chest)) * lift));
}

} // namespace cadenza
