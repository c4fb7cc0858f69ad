// What gestures do to the canonical body: per joint, a rotation away from the pose underneath
// (rest pose or base animation) as a rotation vector in the joint's local frame, and a displacement
// of the root. Rotation vectors (axis times angle, radians) add and scale like the small rotations
// gestures are, so primitives are mixed by weighted sums.
//
// Joint-local axes are the character's at rest (see canonical_body.h), which gives each rotation
// a plain meaning, named below.
#pragma once

#include "core/body/canonical_body.h"

#include <array>

namespace cadenza::gestures {

using body::Joint;

// Positive nods the head, or bends a spine joint, forward (turns +Y toward +Z).
inline Vec3 pitch_forward(float radians) {
	return {radians, 0.0f, 0.0f};
}
// Positive turns toward the character's left (+Z toward +X).
inline Vec3 turn_left(float radians) {
	return {0.0f, radians, 0.0f};
}
// Positive tilts the top toward the character's right (+Y toward -X).
inline Vec3 tilt_right(float radians) {
	return {0.0f, 0.0f, radians};
}
// Positive raises a shoulder (clavicle) of the given side: its outward axis turns up.
inline Vec3 shoulder_raise(Joint shoulder, float radians) {
	return {0.0f, 0.0f, shoulder == Joint::LeftShoulder ? radians : -radians};
}

struct BodyOffsets {
	std::array<Vec3, body::joint_count> rotation{};
	Vec3 root_position{}; // metres, in the skeleton's axes

	Vec3 &operator[](Joint joint) { return rotation[static_cast<size_t>(joint)]; }
	Vec3 operator[](Joint joint) const { return rotation[static_cast<size_t>(joint)]; }
	void clear() { *this = {}; }
	// Offsets from per-joint local rotations (as body/pose_rotations.h gives for a learned pose).
	static BodyOffsets from_rotations(const std::array<Quat, body::joint_count> &rotations) {
		BodyOffsets out;
		for (size_t j = 0; j < rotations.size(); ++j) {
			out.rotation[j] = rotations[j].rotation_vector();
		}
		return out;
	}
	// Adds `other` scaled by `weight`.
	void add(const BodyOffsets &other, float weight) {
		for (size_t i = 0; i < rotation.size(); ++i) {
			rotation[i] += other.rotation[i] * weight;
		}
		root_position += other.root_position * weight;
	}
};

} // namespace cadenza::gestures
