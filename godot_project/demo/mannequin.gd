extends Skeleton3D
## The demo's pianist: a humanoid skeleton (SkeletonProfileHumanoid bone names, Cadenza's canonical
## proportions, identity rests) with a wooden-mannequin body made of primitives, and the thesis
## view of Bogaers (2020): a sphere on each of the 14 canonical joints, a stick to its parent.
## The body only follows the bones, so any humanoid rig with these names can take its place.

const Materials := preload("materials.gd")
const Face := preload("face.gd")
const HEIGHT := 1.75
const HAIR := Color(0.16, 0.1, 0.06)
# Cadenza moves the upper body only, but a seated pianist needs legs: [bone, parent, rest offset].
const LEGS := [
	["LeftUpperLeg", "Hips", Vector3(0.09, -0.06, 0.0)],
	["LeftLowerLeg", "LeftUpperLeg", Vector3(0.0, -0.43, 0.0)],
	["LeftFoot", "LeftLowerLeg", Vector3(0.0, -0.42, 0.0)],
	["LeftToes", "LeftFoot", Vector3(0.0, -0.05, 0.14)],
	["RightUpperLeg", "Hips", Vector3(-0.09, -0.06, 0.0)],
	["RightLowerLeg", "RightUpperLeg", Vector3(0.0, -0.43, 0.0)],
	["RightFoot", "RightLowerLeg", Vector3(0.0, -0.42, 0.0)],
	["RightToes", "RightFoot", Vector3(0.0, -0.05, 0.14)],
]
# The body: [bone, the bone it reaches to, radius]. Each piece is a capsule that turns with its
# bone; the head and hands, which reach to no bone, are in ENDS.
const LIMBS := [
	["Hips", "Spine", 0.12],
	["Spine", "Chest", 0.115],
	["Chest", "UpperChest", 0.125],
	["UpperChest", "Neck", 0.135],
	["Neck", "Head", 0.045],
	["LeftShoulder", "LeftUpperArm", 0.055],
	["LeftUpperArm", "LeftLowerArm", 0.046],
	["LeftLowerArm", "LeftHand", 0.038],
	["RightShoulder", "RightUpperArm", 0.055],
	["RightUpperArm", "RightLowerArm", 0.046],
	["RightLowerArm", "RightHand", 0.038],
	["LeftUpperLeg", "LeftLowerLeg", 0.075],
	["LeftLowerLeg", "LeftFoot", 0.05],
	["LeftFoot", "LeftToes", 0.04],
	["RightUpperLeg", "RightLowerLeg", 0.075],
	["RightLowerLeg", "RightFoot", 0.05],
	["RightFoot", "RightToes", 0.04],
]
# [bone, from, to, radius] in the bone's own space (rests are identity: arms along X); the head
# is face.gd's.
const ENDS := [
	["LeftHand", Vector3(0.02, 0.0, 0.0), Vector3(0.09, 0.0, 0.0), 0.032],
	["RightHand", Vector3(-0.02, 0.0, 0.0), Vector3(-0.09, 0.0, 0.0), 0.032],
]
# Ball joints, as on an artist's mannequin: [bone, radius].
const BALLS := [
	["LeftUpperArm", 0.055],
	["LeftLowerArm", 0.045],
	["LeftHand", 0.036],
	["RightUpperArm", 0.055],
	["RightLowerArm", 0.045],
	["RightHand", 0.036],
	["LeftUpperLeg", 0.08],
	["LeftLowerLeg", 0.06],
	["RightUpperLeg", 0.08],
	["RightLowerLeg", 0.06],
]

## Shows the thesis view (joints and sticks) instead of the mannequin body.
var thesis_view := false:
	set = set_thesis_view

# The nodes holding each view's meshes, by bone name; they follow their bones' posed transforms.
var _body := {}
var _thesis := {}


func _init() -> void:
	CadenzaHumanoid.build_skeleton(self, HEIGHT)
	for leg in LEGS:
		if find_bone(leg[0]) < 0:
			var bone := add_bone(leg[0])
			set_bone_parent(bone, find_bone(leg[1]))
			set_bone_rest(bone, Transform3D(Basis(), leg[2]))
	reset_bone_poses()


func _ready() -> void:
	_build_body()
	_build_thesis_view()
	set_thesis_view(false)
	# Emitted with the pose the modifiers made, before the skeleton puts its own pose back.
	skeleton_updated.connect(_follow_bones)
	_follow_bones()


func set_thesis_view(enabled: bool) -> void:
	thesis_view = enabled
	for attachment in _body.values():
		attachment.visible = not enabled
	for attachment in _thesis.values():
		attachment.visible = enabled


## The spheres of the thesis view, one per canonical joint (for tests and tools).
func thesis_joints() -> Array[Node]:
	return find_children("Joint*", "MeshInstance3D", true, false)


## The sticks of the thesis view, one per canonical joint with a parent.
func thesis_links() -> Array[Node]:
	return find_children("Link*", "MeshInstance3D", true, false)


func _build_body() -> void:
	var wood := Materials.surface(Color(0.68, 0.52, 0.36), 0.55)
	var joints := Materials.surface(Color(0.62, 0.45, 0.3), 0.45)
	for limb in LIMBS:
		var to := get_bone_rest(find_bone(limb[1])).origin
		Materials.capsule(_attach(_body, limb[0]), Vector3.ZERO, to, limb[2], wood)
	for end in ENDS:
		Materials.capsule(_attach(_body, end[0]), end[1], end[2], end[3], wood)
	for ball in BALLS:
		var sphere := MeshInstance3D.new()
		sphere.mesh = Materials.sphere(ball[1], joints)
		_attach(_body, ball[0]).add_child(sphere)
	# The face, so which way the head turns reads from the audience: the bone's axes are the
	# face's (identity rests, facing +Z).
	Face.build(_attach(_body, "Head"), Vector3(0, 0.1, 0.015), Basis(), 0.1, wood, HAIR, true)


func _build_thesis_view() -> void:
	var joint_material := Materials.surface(Color(0.9, 0.2, 0.15), 0.4)
	var link_material := Materials.surface(Color(0.92, 0.92, 0.95), 0.6)
	for joint in CadenzaHumanoid.joint_names():
		var bone := find_bone(joint)
		var sphere := MeshInstance3D.new()
		sphere.name = "Joint" + joint
		sphere.mesh = Materials.sphere(0.032, joint_material)
		_attach(_thesis, joint).add_child(sphere)
		var parent := get_bone_parent(bone)
		if parent >= 0:
			# Hung on the parent, which the stick turns with, reaching to this joint's rest offset.
			var stick := Materials.capsule(
				_attach(_thesis, get_bone_name(parent)),
				Vector3.ZERO,
				get_bone_rest(bone).origin,
				0.012,
				link_material
			)
			stick.name = "Link" + joint


## The node of `view` (a dictionary by bone) that follows `bone_name`, made on first use. (Not a
## BoneAttachment3D: Godot 4.6's release template reports an error for each one at exit.)
func _attach(view: Dictionary, bone_name: String) -> Node3D:
	if not view.has(bone_name):
		var holder := Node3D.new()
		holder.name = ("Thesis" if is_same(view, _thesis) else "Body") + bone_name
		holder.set_meta("bone", find_bone(bone_name))
		add_child(holder)
		view[bone_name] = holder
	return view[bone_name]


func _follow_bones() -> void:
	for view in [_body, _thesis]:
		for holder in view.values():
			holder.transform = get_bone_global_pose(holder.get_meta("bone"))
