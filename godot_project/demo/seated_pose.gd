extends RefCounted
## Seats a humanoid skeleton at a keyboard: a slight lean to the keys, the head looking down at
## them and a little out to the hall, thighs forward, and each hand on a key, reached with a
## two-bone solve. It works in the skeleton's space from the bones' global rests, so any rig with
## SkeletonProfileHumanoid names poses the same whatever its rest axes. Cadenza's gestures then add
## to this pose.

const LEAN_DEGREES := {"Spine": 5.0, "Chest": 3.0, "UpperChest": 2.0, "Neck": 8.0, "Head": 10.0}
# The head turned a little to the pianist's right, towards the hall, as a pianist plays to it.
const TURN_DEGREES := {"Neck": -15.0, "Head": -25.0}
# Which way the elbows point (skeleton space, facing +Z, left = +X): out, down and a little back.
const ELBOW_POLE := Vector3(0.7, -1.0, -0.4)


## Poses `skeleton`; the hand targets are global positions (where the wrists go).
static func apply(skeleton: Skeleton3D, left_hand: Vector3, right_hand: Vector3) -> void:
	skeleton.reset_bone_poses()
	for bone in LEAN_DEGREES:
		_turn(skeleton, bone, Vector3.RIGHT, deg_to_rad(LEAN_DEGREES[bone]))
	for bone in TURN_DEGREES:
		_turn(skeleton, bone, Vector3.UP, deg_to_rad(TURN_DEGREES[bone]))
	for side in ["Left", "Right"]:
		var out := 1.0 if side == "Left" else -1.0
		aim(skeleton, side + "UpperLeg", side + "LowerLeg", Vector3(0.06 * out, -0.12, 1.0))
		aim(skeleton, side + "LowerLeg", side + "Foot", Vector3(0.0, -1.0, 0.12))
		aim(skeleton, side + "Foot", side + "Toes", Vector3(0.0, -0.25, 1.0))
	var to_skeleton := skeleton.global_transform.affine_inverse()
	_reach(skeleton, "Left", to_skeleton * left_hand, ELBOW_POLE)
	_reach(skeleton, "Right", to_skeleton * right_hand, ELBOW_POLE * Vector3(-1, 1, 1))


## Bends upper and lower arm so the hand's joint lands on `target` (skeleton space).
static func _reach(skeleton: Skeleton3D, side: String, target: Vector3, pole: Vector3) -> void:
	var upper := skeleton.find_bone(side + "UpperArm")
	var lower := skeleton.find_bone(side + "LowerArm")
	var hand := skeleton.find_bone(side + "Hand")
	var shoulder := skeleton.get_bone_global_pose(upper).origin
	var a := skeleton.get_bone_rest(lower).origin.length()
	var b := skeleton.get_bone_rest(hand).origin.length()
	var reach := target - shoulder
	var distance := clampf(reach.length(), absf(a - b) + 0.001, a + b - 0.001)
	var along := reach.normalized()
	# The law of cosines gives the shoulder's angle; the pole, made square to the reach, its side.
	var angle := acos(clampf((a * a + distance * distance - b * b) / (2.0 * a * distance), -1, 1))
	var bend := (pole - along * pole.dot(along)).normalized()
	var elbow := shoulder + (along * cos(angle) + bend * sin(angle)) * a
	aim(skeleton, side + "UpperArm", side + "LowerArm", elbow - shoulder)
	aim(skeleton, side + "LowerArm", side + "Hand", shoulder + along * distance - elbow)


## Turns `bone_name` so that its child's joint lies along `direction` (skeleton space).
static func aim(
	skeleton: Skeleton3D, bone_name: String, child_name: String, direction: Vector3
) -> void:
	var bone := skeleton.find_bone(bone_name)
	var parent_basis := _parent_basis(skeleton, bone)
	var unturned := parent_basis * skeleton.get_bone_rest(bone).basis
	var now := unturned * skeleton.get_bone_rest(skeleton.find_bone(child_name)).origin
	var turn := Quaternion(now.normalized(), direction.normalized())
	_set_global_basis(skeleton, bone, parent_basis, Basis(turn) * unturned)


## Turns `bone_name` by `angle` about `axis` (skeleton space), on top of its pose.
static func _turn(skeleton: Skeleton3D, bone_name: String, axis: Vector3, angle: float) -> void:
	var bone := skeleton.find_bone(bone_name)
	var global := skeleton.get_bone_global_pose(bone).basis
	_set_global_basis(skeleton, bone, _parent_basis(skeleton, bone), Basis(axis, angle) * global)


static func _parent_basis(skeleton: Skeleton3D, bone: int) -> Basis:
	var parent := skeleton.get_bone_parent(bone)
	return skeleton.get_bone_global_pose(parent).basis if parent >= 0 else Basis()


static func _set_global_basis(
	skeleton: Skeleton3D, bone: int, parent_basis: Basis, global: Basis
) -> void:
	var local := (parent_basis.inverse() * global).orthonormalized()
	skeleton.set_bone_pose_rotation(bone, local.get_rotation_quaternion())
