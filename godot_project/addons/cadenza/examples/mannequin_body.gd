@tool
extends MeshInstance3D
## A wooden mannequin's body for the humanoid Skeleton3D this is a child of, skinned to it as an
## imported character's mesh is: a capsule along each bone, a ball on the joints and a head that
## shows where it faces, made from the skeleton's rest and bound each to its bone. So it follows
## whatever poses the skeleton (an AnimationPlayer, a MusicGestureModifier3D), in the editor too.
## The bones are found by their SkeletonProfileHumanoid names, through `bone_map` where the rig
## names them otherwise; a piece whose bones the rig lacks is left out.

# [bone, the bone it reaches to, radius]; proportions as Cadenza's canonical body has them.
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
# The hands reach to no bone: each carries on along its forearm, [hand, forearm].
const HANDS := [["LeftHand", "LeftLowerArm"], ["RightHand", "RightLowerArm"]]
const HAND_LENGTH := 0.09
const HAND_RADIUS := 0.032
# The head above its joint (skeleton space at rest: facing +Z, left = +X), and its face.
const HEAD_CENTRE := Vector3(0.0, 0.1, 0.015)
const HEAD_RADIUS := 0.1
const EYES := [Vector3(-0.036, 0.012, 0.086), Vector3(0.036, 0.012, 0.086)]
const EYE_RADIUS := 0.014
const NOSE := Vector3(0.0, -0.015, 0.1)
const NOSE_RADIUS := 0.018
const EYE_COLOR := Color(0.05, 0.04, 0.04)
# The joints a shade darker than the limbs, so the bends read.
const JOINT_SHADE := 0.1
# Few segments: a mannequin reads as one at a distance, and every vertex is skinned each frame.
const SEGMENTS := 16
const CAPSULE_RINGS := 4  # per end cap: a quarter circle in the step of the segments around
const SPHERE_RINGS := 8

## Maps SkeletonProfileHumanoid's names to the rig's (the BoneMap the character's
## MusicGestureModifier3D has); empty where the rig uses those names.
@export var bone_map: BoneMap:
	set(value):
		bone_map = value
		_build()
## The wood's colour.
@export var color := Color(0.68, 0.52, 0.36):
	set(value):
		color = value
		_build()

# The body being made: one surface of every piece, each vertex weighted wholly to one bone.
var _vertices := PackedVector3Array()
var _normals := PackedVector3Array()
var _colors := PackedColorArray()
var _bones := PackedInt32Array()
var _weights := PackedFloat32Array()
var _indices := PackedInt32Array()
# The skin being made, and its bind of each bone that holds a piece, by bone.
var _skin: Skin
var _binds := {}


func _ready() -> void:
	_build()


# Made from the skeleton whenever the scene loads, so the mesh and skin are never saved in it.
func _validate_property(property: Dictionary) -> void:
	if property.name in ["mesh", "skin"]:
		property.usage &= ~PROPERTY_USAGE_STORAGE


func _build() -> void:
	var rig := get_parent() as Skeleton3D
	if not is_node_ready() or rig == null:
		return
	_vertices = PackedVector3Array()
	_normals = PackedVector3Array()
	_colors = PackedColorArray()
	_bones = PackedInt32Array()
	_weights = PackedFloat32Array()
	_indices = PackedInt32Array()
	_binds = {}
	_skin = Skin.new()
	var joint_color := color.darkened(JOINT_SHADE)
	for limb in LIMBS:
		var bone := _bone(rig, limb[0])
		var child := _bone(rig, limb[1])
		if bone >= 0 and child >= 0:
			_capsule(rig, bone, _joint(rig, bone), _joint(rig, child), limb[2])
	for ball in BALLS:
		var bone := _bone(rig, ball[0])
		if bone >= 0:
			_sphere(rig, bone, _joint(rig, bone), ball[1], joint_color)
	for hand in HANDS:
		var bone := _bone(rig, hand[0])
		var forearm := _bone(rig, hand[1])
		if bone >= 0 and forearm >= 0:
			var wrist := _joint(rig, bone)
			var along := (wrist - _joint(rig, forearm)).normalized()
			_capsule(rig, bone, wrist, wrist + along * HAND_LENGTH, HAND_RADIUS)
	var head := _bone(rig, "Head")
	if head >= 0:
		var centre := _joint(rig, head) + HEAD_CENTRE
		_sphere(rig, head, centre, HEAD_RADIUS, color)
		for eye in EYES:
			_sphere(rig, head, centre + eye, EYE_RADIUS, EYE_COLOR)
		_sphere(rig, head, centre + NOSE, NOSE_RADIUS, color)
	var arrays := []
	arrays.resize(Mesh.ARRAY_MAX)
	arrays[Mesh.ARRAY_VERTEX] = _vertices
	arrays[Mesh.ARRAY_NORMAL] = _normals
	arrays[Mesh.ARRAY_COLOR] = _colors
	arrays[Mesh.ARRAY_BONES] = _bones
	arrays[Mesh.ARRAY_WEIGHTS] = _weights
	arrays[Mesh.ARRAY_INDEX] = _indices
	var body := ArrayMesh.new()
	if not _vertices.is_empty():
		body.add_surface_from_arrays(Mesh.PRIMITIVE_TRIANGLES, arrays)
		var wood := StandardMaterial3D.new()
		wood.vertex_color_use_as_albedo = true
		wood.vertex_color_is_srgb = true  # the colours are given as albedo_color takes them
		wood.roughness = 0.55
		body.surface_set_material(0, wood)
	skeleton = NodePath("..")  # the skeleton it was made from
	skin = _skin
	mesh = body


## The rig's bone for a SkeletonProfileHumanoid name, or -1.
func _bone(rig: Skeleton3D, humanoid_name: String) -> int:
	var bone_name := humanoid_name
	if bone_map:
		bone_name = bone_map.get_skeleton_bone_name(humanoid_name)
	return rig.find_bone(bone_name) if bone_name != "" else -1


## Where `bone`'s joint is at rest, in the skeleton's space (this node's, as its child).
func _joint(rig: Skeleton3D, bone: int) -> Vector3:
	return rig.get_bone_global_rest(bone).origin


func _capsule(rig: Skeleton3D, bone: int, from: Vector3, to: Vector3, radius: float) -> void:
	var shape := CapsuleMesh.new()
	shape.radius = radius
	shape.height = (to - from).length() + 2.0 * radius
	shape.radial_segments = SEGMENTS
	shape.rings = CAPSULE_RINGS
	# The capsule's axis is Y; turn it onto from -> to.
	var place := Transform3D(
		Basis(Quaternion(Vector3.UP, (to - from).normalized())), (from + to) / 2
	)
	_add(rig, bone, shape, place, color)


func _sphere(rig: Skeleton3D, bone: int, centre: Vector3, radius: float, tint: Color) -> void:
	var shape := SphereMesh.new()
	shape.radius = radius
	shape.height = 2.0 * radius
	shape.radial_segments = SEGMENTS
	shape.rings = SPHERE_RINGS
	_add(rig, bone, shape, Transform3D(Basis(), centre), tint)


## Appends `shape`, placed in the skeleton's space at rest, weighted wholly to `bone`.
func _add(
	rig: Skeleton3D, bone: int, shape: PrimitiveMesh, place: Transform3D, tint: Color
) -> void:
	if not _binds.has(bone):
		# The skin's bind takes a vertex from the skeleton's space at rest into the bone's.
		_binds[bone] = _skin.get_bind_count()
		_skin.add_named_bind(
			rig.get_bone_name(bone), rig.get_bone_global_rest(bone).affine_inverse()
		)
	var surface := shape.get_mesh_arrays()
	var first := _vertices.size()
	for vertex in surface[Mesh.ARRAY_VERTEX]:
		_vertices.append(place * vertex)
		_colors.append(tint)
		_bones.append_array([_binds[bone], 0, 0, 0])
		_weights.append_array([1.0, 0.0, 0.0, 0.0])
	for normal in surface[Mesh.ARRAY_NORMAL]:
		_normals.append(place.basis * normal)
	for index in surface[Mesh.ARRAY_INDEX]:
		_indices.append(first + index)
