extends Skeleton3D
## The demo's second performer: a singer standing in the curve of the piano, on a rig as a game's
## imported character has it, not as Cadenza names it: Mixamo's bone names as Godot's importer
## gives them ("mixamorig:Spine1" becomes "mixamorig_Spine1": bone names cannot hold ':') and
## Blender-style rests, each bone's Y axis along the bone to its child and rolled about it.
## Its MusicGestureModifier3D finds the canonical joints through singer_bone_map.tres; the body,
## like the pianist's, only follows the bones.

const Materials := preload("materials.gd")
const Face := preload("face.gd")
const PREFIX := "mixamorig_"
# [bone, parent, joint position in skeleton space standing at rest (facing +Z, arms out to the
# sides), roll about the bone in degrees]. Proportions are Cadenza's canonical ones.
const BONES := [
	["Hips", "", Vector3(0, 0.95, 0), 0.0],
	["Spine", "Hips", Vector3(0, 1.05, 0), 8.0],
	["Spine1", "Spine", Vector3(0, 1.17, 0), -12.0],
	["Spine2", "Spine1", Vector3(0, 1.29, 0), 5.0],
	["Neck", "Spine2", Vector3(0, 1.45, 0), 20.0],
	["Head", "Neck", Vector3(0, 1.54, 0), -15.0],
	["HeadTop_End", "Head", Vector3(0, 1.75, 0), 0.0],
	["LeftShoulder", "Spine2", Vector3(0.03, 1.40, 0), 90.0],
	["LeftArm", "LeftShoulder", Vector3(0.17, 1.40, 0), 75.0],
	["LeftForeArm", "LeftArm", Vector3(0.45, 1.40, 0), 100.0],
	["LeftHand", "LeftForeArm", Vector3(0.70, 1.40, 0), 60.0],
	["LeftHandEnd", "LeftHand", Vector3(0.80, 1.40, 0), 0.0],
	["RightShoulder", "Spine2", Vector3(-0.03, 1.40, 0), -90.0],
	["RightArm", "RightShoulder", Vector3(-0.17, 1.40, 0), -75.0],
	["RightForeArm", "RightArm", Vector3(-0.45, 1.40, 0), -100.0],
	["RightHand", "RightForeArm", Vector3(-0.70, 1.40, 0), -60.0],
	["RightHandEnd", "RightHand", Vector3(-0.80, 1.40, 0), 0.0],
	["LeftUpLeg", "Hips", Vector3(0.09, 0.89, 0), 180.0],
	["LeftLeg", "LeftUpLeg", Vector3(0.09, 0.48, 0.01), 170.0],
	["LeftFoot", "LeftLeg", Vector3(0.09, 0.08, 0), 30.0],
	["LeftToeBase", "LeftFoot", Vector3(0.09, 0.02, 0.14), 0.0],
	["RightUpLeg", "Hips", Vector3(-0.09, 0.89, 0), 180.0],
	["RightLeg", "RightUpLeg", Vector3(-0.09, 0.48, 0.01), -170.0],
	["RightFoot", "RightLeg", Vector3(-0.09, 0.08, 0), -30.0],
	["RightToeBase", "RightFoot", Vector3(-0.09, 0.02, 0.14), 0.0],
]
# The body: [bone, the bone it reaches to, radius], a capsule each.
const LIMBS := [
	["Spine", "Spine1", 0.1],
	["Spine1", "Spine2", 0.11],
	["Spine2", "Neck", 0.12],
	["Neck", "Head", 0.042],
	["LeftShoulder", "LeftArm", 0.05],
	["LeftArm", "LeftForeArm", 0.043],
	["LeftForeArm", "LeftHand", 0.035],
	["LeftHand", "LeftHandEnd", 0.03],
	["RightShoulder", "RightArm", 0.05],
	["RightArm", "RightForeArm", 0.043],
	["RightForeArm", "RightHand", 0.035],
	["RightHand", "RightHandEnd", 0.03],
	["LeftLeg", "LeftFoot", 0.045],
	["LeftFoot", "LeftToeBase", 0.038],
	["RightLeg", "RightFoot", 0.045],
	["RightFoot", "RightToeBase", 0.038],
]
const DRESS_LENGTH := 0.5

# The nodes holding the body's meshes, by bone; they follow their bones' posed transforms.
var _body := {}


func _init() -> void:
	var globals := {}
	for entry in BONES:
		var bone := add_bone(PREFIX + entry[0])
		var global := Transform3D(_along_bone(entry), entry[2])
		globals[entry[0]] = global
		if entry[1] != "":
			set_bone_parent(bone, find_bone(PREFIX + entry[1]))
			global = globals[entry[1]].affine_inverse() * global
		set_bone_rest(bone, global)
	reset_bone_poses()


func _ready() -> void:
	_build_body()
	skeleton_updated.connect(_follow_bones)
	_follow_bones()


## The basis of a bone's rest in skeleton space: Y towards its child (the next bone that names it
## as parent; a bone without one carries on its parent's way), then `roll` about that axis.
static func _along_bone(entry: Array) -> Basis:
	var direction := Vector3.ZERO
	for other in BONES:
		if other[1] == entry[0]:
			direction = other[2] - entry[2]
			break
	if direction == Vector3.ZERO:
		for other in BONES:
			if other[0] == entry[1]:
				direction = entry[2] - other[2]
	var y := direction.normalized()
	var side := Vector3.BACK if absf(y.dot(Vector3.BACK)) < 0.9 else Vector3.RIGHT
	var x := side.cross(y).normalized()
	return Basis(y, deg_to_rad(entry[3])) * Basis(x, y, x.cross(y))


func _build_body() -> void:
	var skin := Materials.surface(Color(0.8, 0.6, 0.46), 0.55)
	var gown := Materials.surface(Color(0.15, 0.35, 0.75), 0.6)
	for limb in LIMBS:
		var material := gown if limb[0].begins_with("Spine") else skin
		var to := get_bone_rest(find_bone(PREFIX + limb[1])).origin
		Materials.capsule(_attach(limb[0]), Vector3.ZERO, to, limb[2], material)
	# A gown from the waist down, hung on the hips so it sways with them; in skeleton space turned
	# into the bone's.
	var hips := _attach("Hips")
	var dress := MeshInstance3D.new()
	dress.mesh = Materials.cone(0.13, 0.3, DRESS_LENGTH, gown)
	var to_bone := get_bone_global_rest(find_bone(PREFIX + "Hips")).basis.inverse()
	dress.transform = Transform3D(to_bone, to_bone * Vector3(0, 0.1 - DRESS_LENGTH / 2.0, 0))
	hips.add_child(dress)
	var head := find_bone(PREFIX + "Head")
	var face_orientation := get_bone_global_rest(head).basis.inverse()
	Face.build(
		_attach("Head"),
		face_orientation * Vector3(0, 0.1, 0.015),
		face_orientation,
		0.1,
		skin,
		Color(0.45, 0.2, 0.08),
		false
	)


func _attach(bone_name: String) -> Node3D:
	if not _body.has(bone_name):
		var holder := Node3D.new()
		holder.name = "Body" + bone_name
		holder.set_meta("bone", find_bone(PREFIX + bone_name))
		add_child(holder)
		_body[bone_name] = holder
	return _body[bone_name]


func _follow_bones() -> void:
	for holder in _body.values():
		holder.transform = get_bone_global_pose(holder.get_meta("bone"))
