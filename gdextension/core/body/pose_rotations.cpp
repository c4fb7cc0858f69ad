#include "core/body/pose_rotations.h"

namespace cadenza::body {

namespace {

constexpr int none = -1;

// The child each joint aims its bone at.
constexpr std::array<int, joint_count> aim_child = {static_cast<int>(Joint::Spine), static_cast<int>(Joint::Chest),
		static_cast<int>(Joint::UpperChest), static_cast<int>(Joint::Neck), static_cast<int>(Joint::Head), none,
		static_cast<int>(Joint::LeftUpperArm), static_cast<int>(Joint::LeftLowerArm), static_cast<int>(Joint::LeftHand),
		none, static_cast<int>(Joint::RightUpperArm), static_cast<int>(Joint::RightLowerArm),
		static_cast<int>(Joint::RightHand), none};

Vec3 at(const Positions &p, Joint j) {
	return p[static_cast<size_t>(j)];
}

// The rotation taking the frame spanned by (a0, b0) onto the one spanned by (a, b): a0 onto a
// exactly, then b0 as near b as that allows.
Quat frame_rotation(Vec3 a0, Vec3 b0, Vec3 a, Vec3 b) {
	const Quat swing = Quat::between(a0, a);
	if (a.length() < 1e-6f) { // no aim to turn about (a pose with joints on top of each other)
		return swing;
	}
	const Vec3 b_swung = swing.rotate(b0);
	const Vec3 axis = a * (1.0f / a.length());
	// Both side vectors with their components along the aim axis removed.
	const Vec3 from = b_swung - axis * axis.dot(b_swung), to = b - axis * axis.dot(b);
	if (from.length() < 1e-6f || to.length() < 1e-6f) {
		return swing;
	}
	return Quat::between(from, to) * swing;
}

} // namespace

std::array<Quat, joint_count> pose_rotations(const Positions &reference, const Positions &pose) {
	std::array<Quat, joint_count> world, local;
	for (size_t j = 0; j < joints().size(); ++j) {
		const int parent = joints()[j].parent;
		const Quat parent_world = parent < 0 ? Quat{} : world[static_cast<size_t>(parent)];
		const int child = aim_child[j];
		if (child == none) {
			world[j] = parent_world;
			local[j] = {};
			continue;
		}
		const auto c = static_cast<size_t>(child);
		const Vec3 rest_bone = reference[c] - reference[j], bone = pose[c] - pose[j];
		Quat turn = Quat::between(parent_world.rotate(rest_bone), bone);
		if (static_cast<Joint>(j) == Joint::UpperChest) {
			const Vec3 rest_side = at(reference, Joint::LeftShoulder) - at(reference, Joint::RightShoulder);
			const Vec3 side = at(pose, Joint::LeftShoulder) - at(pose, Joint::RightShoulder);
			turn = frame_rotation(parent_world.rotate(rest_bone), parent_world.rotate(rest_side), bone, side);
		}
		world[j] = (turn * parent_world).normalized();
		local[j] = (parent_world.inverse() * world[j]).normalized();
	}
	return local;
}

Positions reference_posed_positions(const Positions &reference, const std::array<Quat, joint_count> &local_rotations) {
	std::array<Quat, joint_count> world;
	Positions positions;
	for (size_t j = 0; j < joints().size(); ++j) {
		const int parent = joints()[j].parent;
		if (parent < 0) {
			positions[j] = reference[j];
			world[j] = local_rotations[j];
			continue;
		}
		const auto p = static_cast<size_t>(parent);
		positions[j] = positions[p] + world[p].rotate(reference[j] - reference[p]);
		world[j] = world[p] * local_rotations[j];
	}
	return positions;
}

} // namespace cadenza::body
