#include "nodes/skeleton_retarget.h"

#include "core/body/retarget.h"

namespace cadenza {

namespace {

Quat rotation_of(const gd::Basis &b) {
	const auto row = [](const gd::Vector3 &r) { return Vec3{r.x, r.y, r.z}; };
	return Quat::from_rows(row(b.rows[0]), row(b.rows[1]), row(b.rows[2]));
}

gd::Quaternion to_godot(Quat q) {
	return {q.x, q.y, q.z, q.w};
}

Quat from_godot(gd::Quaternion q) {
	return {q.x, q.y, q.z, q.w};
}

} // namespace

gd::String SkeletonRetarget::bone_name(const body::JointInfo &joint, const gd::Ref<gd::BoneMap> &bone_map) {
	const gd::String canonical(joint.name);
	if (bone_map.is_valid()) {
		gd::String mapped(bone_map->get_skeleton_bone_name(gd::StringName(canonical)));
		if (mapped.length() > 0) {
			return mapped;
		}
	}
	return canonical;
}

void SkeletonRetarget::bind(const gd::Skeleton3D &skeleton, const gd::Ref<gd::BoneMap> &bone_map) {
	for (size_t j = 0; j < body::joints().size(); ++j) {
		const int32_t b = static_cast<int32_t>(skeleton.find_bone(bone_name(body::joints()[j], bone_map)));
		bones_[j] = b;
		if (b >= 0) {
			global_rest_[j] = rotation_of(skeleton.get_bone_global_rest(b).basis);
			rest_[j] = rotation_of(skeleton.get_bone_rest(b).basis);
		}
	}
	const int32_t hips = bone(body::Joint::Hips);
	if (hips >= 0) {
		const gd::Vector3 origin = skeleton.get_bone_rest(hips).origin;
		hips_rest_position_ = {origin.x, origin.y, origin.z};
		const int64_t parent = skeleton.get_bone_parent(hips);
		hips_parent_rest_inverse_ =
				parent >= 0 ? rotation_of(skeleton.get_bone_global_rest(parent).basis).inverse() : Quat{};
		// Engine calls resolve their method on first use, under a lock; apply() first moves the
		// root only once a gesture does, mid-performance, so its calls are made once here (the
		// position written back as it is).
		gd::Skeleton3D writable = skeleton;
		writable.set_bone_pose_position(hips, skeleton.get_bone_pose_position(hips));
	}
	skeleton_ = skeleton.ptr();
	bone_count_ = skeleton.get_bone_count();
}

bool SkeletonRetarget::bound_to(const gd::Skeleton3D &skeleton) const {
	return skeleton.ptr() == skeleton_ && skeleton.get_bone_count() == bone_count_;
}

int SkeletonRetarget::mapped_count() const {
	int mapped = 0;
	for (const int32_t b : bones_) {
		mapped += b >= 0;
	}
	return mapped;
}

void SkeletonRetarget::apply(gd::Skeleton3D &skeleton, const gestures::BodyOffsets &offsets) const {
	for (size_t j = 0; j < bones_.size(); ++j) {
		const int32_t b = bones_[j];
		if (b < 0 || offsets.rotation[j] == Vec3{}) {
			continue;
		}
		const Quat pose = from_godot(skeleton.get_bone_pose_rotation(b));
		skeleton.set_bone_pose_rotation(b, to_godot(body::offset_pose(pose, global_rest_[j], offsets.rotation[j])));
	}
	const int32_t hips = bone(body::Joint::Hips);
	if (hips >= 0 && !(offsets.root_position == Vec3{})) {
		const gd::Vector3 p = skeleton.get_bone_pose_position(hips);
		const Vec3 move = hips_parent_rest_inverse_.rotate(offsets.root_position);
		skeleton.set_bone_pose_position(hips, {p.x + move.x, p.y + move.y, p.z + move.z});
	}
}

gd::Quaternion SkeletonRetarget::rest_rotation_with(body::Joint joint, const gestures::BodyOffsets &offsets) const {
	const auto j = static_cast<size_t>(joint);
	return to_godot(body::offset_pose(rest_[j], global_rest_[j], offsets.rotation[j]));
}

gd::Vector3 SkeletonRetarget::rest_position_with(const gestures::BodyOffsets &offsets) const {
	const Vec3 p = hips_rest_position_ + hips_parent_rest_inverse_.rotate(offsets.root_position);
	return {p.x, p.y, p.z};
}

} // namespace cadenza
