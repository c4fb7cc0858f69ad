extends RefCounted
## Stands the singer: arms down at the sides, the forearms forward and the hands together in front
## of the waist, as a singer holds them. Like seated_pose.gd it works in the skeleton's space from
## the bones' global rests, so the rig's own bone axes do not matter; the bones are found by their
## canonical names through `bone_map`. Cadenza's gestures then add to this pose.

const SeatedPose := preload("seated_pose.gd")
# Skeleton-space directions (facing +Z, left = +X) of each arm's bones, for the left side.
const UPPER_ARM := Vector3(0.12, -1.0, 0.1)
const LOWER_ARM := Vector3(-0.45, 0.35, 1.0)


static func apply(skeleton: Skeleton3D, bone_map: BoneMap) -> void:
	skeleton.reset_bone_poses()
	var bone := func(joint: String) -> String: return bone_map.get_skeleton_bone_name(joint)
	for side in ["Left", "Right"]:
		var mirror := Vector3(1, 1, 1) if side == "Left" else Vector3(-1, 1, 1)
		var arm := [side + "UpperArm", side + "LowerArm", side + "Hand"]
		SeatedPose.aim(skeleton, bone.call(arm[0]), bone.call(arm[1]), UPPER_ARM * mirror)
		SeatedPose.aim(skeleton, bone.call(arm[1]), bone.call(arm[2]), LOWER_ARM * mirror)
