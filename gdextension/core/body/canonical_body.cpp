#include "core/body/canonical_body.h"

#include "core/body/pose_rotations.h"

namespace cadenza::body {

namespace {

// Proportions of an adult of reference_height: hips at 0.95 m, head joint (skull base) at 1.54 m,
// shoulders 0.17 m from the midline, arms horizontal.
constexpr std::array<JointInfo, joint_count> table = {{
		{"Hips", -1, {0.0f, 0.95f, 0.0f}, Region::Torso},
		{"Spine", 0, {0.0f, 0.10f, 0.0f}, Region::Torso},
		{"Chest", 1, {0.0f, 0.12f, 0.0f}, Region::Torso},
		{"UpperChest", 2, {0.0f, 0.12f, 0.0f}, Region::Torso},
		{"Neck", 3, {0.0f, 0.16f, 0.0f}, Region::Head},
		{"Head", 4, {0.0f, 0.09f, 0.0f}, Region::Head},
		{"LeftShoulder", 3, {0.03f, 0.11f, 0.0f}, Region::LeftArm},
		{"LeftUpperArm", 6, {0.14f, 0.0f, 0.0f}, Region::LeftArm},
		{"LeftLowerArm", 7, {0.28f, 0.0f, 0.0f}, Region::LeftArm},
		{"LeftHand", 8, {0.25f, 0.0f, 0.0f}, Region::LeftArm},
		{"RightShoulder", 3, {-0.03f, 0.11f, 0.0f}, Region::RightArm},
		{"RightUpperArm", 10, {-0.14f, 0.0f, 0.0f}, Region::RightArm},
		{"RightLowerArm", 11, {-0.28f, 0.0f, 0.0f}, Region::RightArm},
		{"RightHand", 12, {-0.25f, 0.0f, 0.0f}, Region::RightArm},
}};

} // namespace

const std::array<JointInfo, joint_count> &joints() {
	return table;
}

const JointInfo &info(Joint joint) {
	return table[static_cast<size_t>(joint)];
}

std::optional<Joint> find_joint(std::string_view name) {
	for (size_t i = 0; i < table.size(); ++i) {
		if (table[i].name == name) {
			return static_cast<Joint>(i);
		}
	}
	return std::nullopt;
}

Vec3 rest_position(Joint joint, float height) {
	Vec3 position;
	for (int i = static_cast<int>(joint); i >= 0; i = table[static_cast<size_t>(i)].parent) {
		position = position + table[static_cast<size_t>(i)].rest_offset;
	}
	return position * (height / reference_height);
}

std::array<Vec3, joint_count> posed_positions(
		const std::array<Quat, joint_count> &local_rotations, Vec3 root_offset, float height) {
	std::array<Vec3, joint_count> rest;
	for (size_t i = 0; i < rest.size(); ++i) {
		rest[i] = rest_position(static_cast<Joint>(i), height);
	}
	std::array<Vec3, joint_count> positions = reference_posed_positions(rest, local_rotations);
	for (Vec3 &p : positions) {
		p += root_offset;
	}
	return positions;
}

} // namespace cadenza::body
