extends RefCounted
## A head that shows where it faces, made of primitives: a skull, eyes, brows, a nose, a mouth,
## ears, hair over the crown and the back, and glasses if asked. Built in the head's own frame
## (+Z the way it faces, +Y up), which `orientation` turns into the bone's space, so a rig with any
## rest axes gets the same face.

const Materials := preload("materials.gd")


## Adds the head to `parent` (a node that follows the head bone): its centre at `centre` (bone
## space), `radius` the skull's, `orientation` the bone-space basis of the face's frame.
static func build(
	parent: Node3D,
	centre: Vector3,
	orientation: Basis,
	radius: float,
	skin: Material,
	hair_color: Color,
	glasses: bool
) -> Node3D:
	var head := Node3D.new()
	head.name = "Face"
	head.transform = Transform3D(orientation, centre)
	parent.add_child(head)
	var dark := Materials.surface(Color(0.05, 0.04, 0.04), 0.4)
	var hair := Materials.surface(hair_color, 0.8)
	# A skull a little taller than wide, the jaw forward.
	_part(head, Materials.sphere(radius, skin), Vector3.ZERO, Vector3(0.92, 1.08, 1.0))
	_part(head, Materials.sphere(radius * 0.72, skin), Vector3(0, -0.45, 0.25) * radius)
	for side in [-1.0, 1.0]:
		var eye := Vector3(0.36 * side, 0.12, 0.86) * radius
		_part(
			head,
			Materials.sphere(radius * 0.13, Materials.surface(Color(0.95, 0.95, 0.92), 0.3)),
			eye
		)
		_part(head, Materials.sphere(radius * 0.08, dark), eye + Vector3(0, 0, 0.09) * radius)
		_part(
			head,
			_box(Vector3(0.32, 0.06, 0.08) * radius, hair),
			eye + Vector3(0, 0.2, 0.06) * radius
		)
		_part(head, Materials.sphere(radius * 0.2, skin), Vector3(0.93 * side, 0, 0) * radius)
		if glasses:
			var rim := TorusMesh.new()
			rim.inner_radius = radius * 0.2
			rim.outer_radius = radius * 0.26
			rim.rings = Materials.round_segments(rim.outer_radius)
			rim.ring_segments = Materials.round_segments(
				(rim.outer_radius - rim.inner_radius) / 2.0
			)
			rim.material = dark
			# A torus lies in its XZ plane: turned a quarter about X, it faces forward.
			var lens := _part(head, rim, eye + Vector3(0, 0, 0.2) * radius)
			lens.rotation.x = PI / 2.0
			_part(
				head,
				_box(Vector3(0.04, 0.04, 0.9) * radius, dark),
				Vector3(0.93 * side, 0.12, 0.5) * radius
			)
	if glasses:
		_part(head, _box(Vector3(0.25, 0.04, 0.04) * radius, dark), Vector3(0, 0.14, 1.06) * radius)
	var nose := Materials.cone(radius * 0.05, radius * 0.16, radius * 0.4, skin)
	# The cone's axis is Y: tipped forward, its point forward and down.
	_part(head, nose, Vector3(0, -0.12, 1.0) * radius).rotation.x = deg_to_rad(70.0)
	var lips := Materials.surface(Color(0.55, 0.18, 0.16), 0.5)
	_part(head, _box(Vector3(0.38, 0.07, 0.1) * radius, lips), Vector3(0, -0.48, 0.88) * radius)
	# Hair: a cap over the crown and the back of the head, leaving the face bare.
	var cap := Materials.sphere(radius * 1.08, hair)
	cap.is_hemisphere = true
	cap.height = radius * 1.08
	var crown := _part(head, cap, Vector3(0, 0.08, -0.08) * radius, Vector3(0.96, 1.0, 1.0))
	crown.rotation.x = deg_to_rad(-35.0)
	return head


static func _part(
	head: Node3D, mesh: Mesh, position: Vector3, scale := Vector3.ONE
) -> MeshInstance3D:
	var part := MeshInstance3D.new()
	part.mesh = mesh
	part.position = position
	part.scale = scale
	head.add_child(part)
	return part


static func _box(size: Vector3, material: Material) -> BoxMesh:
	var mesh := BoxMesh.new()
	mesh.size = size
	mesh.material = material
	return mesh
