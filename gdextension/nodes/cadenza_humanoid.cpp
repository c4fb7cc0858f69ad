#include "nodes/cadenza_humanoid.h"

#include "binding/errors.h"
#include "core/body/canonical_body.h"

namespace cadenza {

void CadenzaHumanoid::bind_members(gd::ClassBinder<CadenzaHumanoid> &b) {
	b.method("joint_names", &CadenzaHumanoid::joint_names);
	b.method("build_skeleton", &CadenzaHumanoid::build_skeleton, {"skeleton", "height"},
			{gd::Variant(static_cast<double>(body::reference_height))});
}

gd::PackedStringArray CadenzaHumanoid::joint_names() {
	gd::PackedStringArray names;
	for (const body::JointInfo &joint : body::joints()) {
		names.push_back(gd::String(joint.name));
	}
	return names;
}

int64_t CadenzaHumanoid::build_skeleton(gd::Skeleton3D skeleton, double height) {
	if (!skeleton) {
		GD_ERROR("CadenzaHumanoid.build_skeleton: skeleton is null.");
		return 0;
	}
	if (!(height > 0.1 && height < 10.0)) {
		GD_ERROR("CadenzaHumanoid.build_skeleton: height must be between 0.1 and 10 metres, got " +
				 std::to_string(height) + ".");
		return 0;
	}
	const float scale = static_cast<float>(height) / body::reference_height;
	int64_t added = 0;
	for (const body::JointInfo &joint : body::joints()) {
		const gd::String name(joint.name);
		if (skeleton.find_bone(name) >= 0) {
			continue;
		}
		const int64_t bone = skeleton.add_bone(name);
		if (joint.parent >= 0) {
			skeleton.set_bone_parent(bone, skeleton.find_bone(gd::String(body::joints()[joint.parent].name)));
		}
		const Vec3 offset = joint.rest_offset * scale;
		gd::Transform3D rest;
		rest.origin = {offset.x, offset.y, offset.z};
		skeleton.set_bone_rest(bone, rest);
		skeleton.set_bone_pose(bone, rest);
		++added;
	}
	return added;
}

} // namespace cadenza
