@tool
extends Node3D
## A grand piano made of primitives: 88 keys, the key bed, a case shaped like a grand's (straight
## on the bass side, curved on the treble side), its lid propped open and three legs. The origin is
## on the floor under the middle of the keyboard's front edge; the keys run along X with the lowest
## (A0) at +X, which is the left hand of a pianist facing +Z.

const Materials := preload("materials.gd")
const KEY_TOP := 0.74  # height of the white keys' top, metres
const WHITE_WIDTH := 0.0235
const WHITE_LENGTH := 0.15
const BLACK_WIDTH := 0.012
const BLACK_LENGTH := 0.095
const LOWEST := 21  # A0
const HIGHEST := 108  # C8
const CASE_BOTTOM := 0.6
const CASE_TOP := 0.98
# The case's outline seen from above, (x, z): the long straight bass side, the tail, the bentside.
const OUTLINE := [
	Vector2(0.72, 0.17),
	Vector2(0.72, 1.85),
	Vector2(0.62, 1.98),
	Vector2(0.42, 2.02),
	Vector2(0.2, 1.95),
	Vector2(-0.05, 1.72),
	Vector2(-0.3, 1.4),
	Vector2(-0.52, 1.12),
	Vector2(-0.68, 0.9),
	Vector2(-0.72, 0.7),
	Vector2(-0.72, 0.17),
]
const LID_OPEN_DEGREES := 32.0


func _ready() -> void:
	var ebony := Materials.surface(Color(0.14, 0.13, 0.14), 0.2)
	var ivory := Materials.surface(Color(0.95, 0.93, 0.88), 0.3)
	_build_keys(ivory, ebony)
	# Key bed and the cheeks either side of the keys.
	var keyboard_width := WHITE_WIDTH * _white_count()
	_box(Vector3(keyboard_width + 0.06, 0.11, 0.32), Vector3(0, KEY_TOP - 0.075, 0.1), ebony)
	for side in [-1.0, 1.0]:
		var cheek_x: float = side * (keyboard_width / 2.0 + 0.03)
		_box(Vector3(0.06, 0.08, 0.2), Vector3(cheek_x, KEY_TOP, 0.07), ebony)
	_box(Vector3(keyboard_width, 0.2, 0.05), Vector3(0, KEY_TOP + 0.1, 0.175), ebony)
	_slab(CASE_BOTTOM, CASE_TOP - CASE_BOTTOM, ebony, self)
	# The lid hinges on the bass side and opens towards the treble side, as on a concert stage.
	var hinge := Node3D.new()
	hinge.position = Vector3(0.72, CASE_TOP, 0)
	hinge.rotation.z = -deg_to_rad(LID_OPEN_DEGREES)
	add_child(hinge)
	var lid := _slab(0.0, 0.02, ebony, hinge)
	lid.position.x = -0.72
	# The prop stick, from the case to the lid above it.
	var prop_height := 1.02 * tan(deg_to_rad(LID_OPEN_DEGREES))
	_box(Vector3(0.02, prop_height, 0.02), Vector3(-0.3, CASE_TOP + prop_height / 2, 1.0), ebony)
	for leg in [Vector2(0.6, 0.35), Vector2(-0.6, 0.35), Vector2(0.35, 1.8)]:
		_box(Vector3(0.09, CASE_BOTTOM, 0.09), Vector3(leg.x, CASE_BOTTOM / 2.0, leg.y), ebony)


## Where the middle of `note`'s key is, on its top surface, in global space.
func key_position(note: int) -> Vector3:
	return global_transform * _key_top(note)


## The same in the piano's own space.
func _key_top(note: int) -> Vector3:
	var black := _is_black(note)
	var top := KEY_TOP + (0.012 if black else 0.0)
	var z := WHITE_LENGTH - BLACK_LENGTH / 2.0 if black else WHITE_LENGTH * 0.4
	return Vector3(_key_x(note), top, z)


func _build_keys(ivory: Material, ebony: Material) -> void:
	for note in range(LOWEST, HIGHEST + 1):
		var black := _is_black(note)
		var size := (
			Vector3(BLACK_WIDTH, 0.012, BLACK_LENGTH)
			if black
			else Vector3(WHITE_WIDTH - 0.001, 0.022, WHITE_LENGTH)
		)
		var centre := _key_top(note)
		centre.y -= size.y / 2.0
		centre.z = WHITE_LENGTH - size.z / 2.0  # keys end together at the back
		_box(size, centre, ebony if black else ivory).name = "Key%d" % note


func _key_x(note: int) -> float:
	# White keys sit side by side; a black key sits on the boundary after the white key below it.
	var whites_below := 0
	for n in range(LOWEST, note):
		whites_below += int(not _is_black(n))
	var x := (whites_below + 0.5) * WHITE_WIDTH
	if _is_black(note):
		x -= WHITE_WIDTH / 2.0
	return _white_count() * WHITE_WIDTH / 2.0 - x


func _white_count() -> int:
	var count := 0
	for n in range(LOWEST, HIGHEST + 1):
		count += int(not _is_black(n))
	return count


static func _is_black(note: int) -> bool:
	return note % 12 in [1, 3, 6, 8, 10]


func _box(size: Vector3, centre: Vector3, material: Material) -> MeshInstance3D:
	var mesh := BoxMesh.new()
	mesh.size = size
	mesh.material = material
	var instance := MeshInstance3D.new()
	instance.mesh = mesh
	instance.position = centre
	add_child(instance)
	return instance


## The case's outline, extruded `height` up from `bottom`, under `parent`.
func _slab(bottom: float, height: float, material: Material, parent: Node3D) -> CSGPolygon3D:
	var slab := CSGPolygon3D.new()
	slab.polygon = PackedVector2Array(OUTLINE)
	slab.depth = height
	slab.material = material
	# The polygon lies in the node's XY plane and extrudes along -Z: turned about X, that is the
	# floor plan extruded upwards.
	slab.rotation.x = PI / 2.0
	slab.position.y = bottom
	parent.add_child(slab)
	return slab
