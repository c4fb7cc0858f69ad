// Retargeting: carrying a canonical joint's rotation offset onto a rig's bone.
//
// Offsets are rotations in the character's axes (X left, Y up, Z forward; the skeleton faces +Z in
// its own space, as Godot's humanoid rigs do). A rig's bone has axes of its own (Blender-style
// bones point Y along the bone, others differ), given by its global rest rotation. Conjugating by
// that rotation expresses the same rotation, about the same skeleton-space axis, in the bone's axes.
// Post-multiplied onto the bone's current local pose, it turns the bone and everything below it by
// the offset after whatever the base animation did, keeping the animation and the bone's twist.
// Any rig, whatever its rest axes, then moves the same in skeleton space.
#pragma once

#include "core/math/vector_math.h"

namespace cadenza::body {

// The local-pose factor for a bone whose global rest rotation is `global_rest`: the offset
// conjugated by it, which is the rotation about the offset's axis turned into the bone's axes
// (a rotation of one vector, not two products of rotations: a crowd does this 14 times a character
// a frame).
inline Quat bone_space_offset(Quat global_rest, Vec3 offset_rotation_vector) {
	return Quat::from_rotation_vector(global_rest.inverse().rotate(offset_rotation_vector));
}

// The bone's new local pose rotation: `pose` (from its rest or base animation) turned by the offset.
inline Quat offset_pose(Quat pose, Quat global_rest, Vec3 offset_rotation_vector) {
	return (pose * bone_space_offset(global_rest, offset_rotation_vector)).normalized();
}

} // namespace cadenza::body
