// Cadenza's canonical upper body: the 14 joints every gesture, model and retargeting step shares.
//
// Names, hierarchy and parents are those of Godot's SkeletonProfileHumanoid. Conventions match
// Godot's: metres, Y up, the character faces +Z, its left side is +X. In the rest pose every joint's
// rotation is identity, so a joint's local axes are the character's axes (X: to its left, Y: up,
// Z: forward). Rest offsets describe an adult of `reference_height` in a T-pose.
#pragma once

#include "core/math/vector_math.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace cadenza::body {

enum class Joint : uint8_t {
	Hips,
	Spine,
	Chest,
	UpperChest,
	Neck,
	Head,
	LeftShoulder,
	LeftUpperArm,
	LeftLowerArm,
	LeftHand,
	RightShoulder,
	RightUpperArm,
	RightLowerArm,
	RightHand,
};
inline constexpr int joint_count = 14;

// Body regions, for per-region gesture masks.
enum class Region : uint8_t { Torso, Head, LeftArm, RightArm };

struct JointInfo {
	std::string_view name;
	int parent;		  // index into joints(); -1 for the root
	Vec3 rest_offset; // from the parent joint (from the skeleton origin for the root), metres
	Region region;
};

inline constexpr float reference_height = 1.75f;

const std::array<JointInfo, joint_count> &joints();
const JointInfo &info(Joint joint);
std::optional<Joint> find_joint(std::string_view name);

// Rest position in skeleton space of a body `height` metres tall.
Vec3 rest_position(Joint joint, float height = reference_height);

// Skeleton-space positions of every joint when each turns by `local_rotations` from its rest pose
// and the root moves by `root_offset`: forward kinematics, for checking what gestures do to a body.
std::array<Vec3, joint_count> posed_positions(
		const std::array<Quat, joint_count> &local_rotations, Vec3 root_offset = {}, float height = reference_height);

} // namespace cadenza::body
