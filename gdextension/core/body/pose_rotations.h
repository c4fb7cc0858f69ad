// From joint positions to joint rotations: what turns a learned model's predicted positions into
// rotation offsets that can be mixed with the procedural gestures and retargeted onto any rig.
//
// Each joint is turned so that its bone toward its aim child (Hips -> Spine, ..., LowerArm -> Hand)
// points where the pose has it, by the shortest rotation; UpperChest, where neck and shoulders
// branch, is turned so that the shoulder line follows too, which keeps torso twist. Joints with no
// child (Head, hands) keep their parent's orientation. Rotations are relative to a reference pose
// (the model's rest pose), local to each joint's parent, in the character's axes.
#pragma once

#include "core/body/canonical_body.h"

#include <array>

namespace cadenza::body {

using Positions = std::array<Vec3, joint_count>;

// Local rotations that carry `reference`'s bones onto `pose`'s directions; forward kinematics of
// `reference` with them (see reference_posed_positions) reproduces `pose`'s bone directions.
std::array<Quat, joint_count> pose_rotations(const Positions &reference, const Positions &pose);

// Forward kinematics from an arbitrary reference pose: positions of `reference`'s bones turned by
// `local_rotations` (bone lengths stay the reference's).
Positions reference_posed_positions(const Positions &reference, const std::array<Quat, joint_count> &local_rotations);

} // namespace cadenza::body
