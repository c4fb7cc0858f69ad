// The canonical joints on one Skeleton3D: which bone each is (SkeletonProfileHumanoid names, or the
// names a BoneMap gives them), the bones' rest orientations, and applying gesture offsets to the
// skeleton's pose the way core/body/retarget.h describes.
#pragma once

#include "binding/class_db.h"
#include "core/body/canonical_body.h"
#include "core/gestures/body_offsets.h"

#include <array>

namespace cadenza {

class SkeletonRetarget {
public:
	// The skeleton's name for a canonical joint: through bone_map when it maps the joint.
	static gd::String bone_name(const body::JointInfo &joint, const gd::Ref<gd::BoneMap> &bone_map);

	// Looks every joint up and caches the rests. Not per frame: when the skeleton or map changes.
	void bind(const gd::Skeleton3D &skeleton, const gd::Ref<gd::BoneMap> &bone_map);
	// True when bound to this skeleton as it is now (same object, same bone count).
	bool bound_to(const gd::Skeleton3D &skeleton) const;
	void unbind() { skeleton_ = nullptr; }
	int mapped_count() const;
	int32_t bone(body::Joint joint) const { return bones_[static_cast<size_t>(joint)]; }

	// Turns the skeleton's current pose (its rest, or what animations set this frame) by `offsets`.
	void apply(gd::Skeleton3D &skeleton, const gestures::BodyOffsets &offsets) const;
	// What apply() gives a bone posed at its rest: the keys of a baked animation.
	gd::Quaternion rest_rotation_with(body::Joint joint, const gestures::BodyOffsets &offsets) const;
	gd::Vector3 rest_position_with(const gestures::BodyOffsets &offsets) const; // of the Hips bone

private:
	GDExtensionObjectPtr skeleton_ = nullptr;
	int64_t bone_count_ = -1;
	std::array<int32_t, body::joint_count> bones_{};
	std::array<Quat, body::joint_count> global_rest_{}; // rotation of each mapped bone's global rest
	std::array<Quat, body::joint_count> rest_{};		// its local rest rotation
	Vec3 hips_rest_position_{};
	Quat hips_parent_rest_inverse_{}; // turns skeleton-space moves into the Hips bone's parent space
};

} // namespace cadenza
