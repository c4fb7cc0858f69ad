extends RefCounted
## The plain materials and primitive shapes the demo's props and figures are made of.

## About how many pixels a metre is at the closest of the demo's performers, at 1280x720.
const PIXELS_PER_METRE := 600.0
## How far inside a true circle a round shape's outline may fall on screen, in pixels.
const OUTLINE_PIXELS := 0.5


static func surface(color: Color, roughness: float) -> StandardMaterial3D:
	var material := StandardMaterial3D.new()
	material.albedo_color = color
	material.roughness = roughness
	return material


## Segments around a round shape of `radius`: as few as keep its outline within OUTLINE_PIXELS of a
## circle. The software renderer's time goes with the vertices it transforms, once for each light
## and shadow: Godot's default of 64 for every shape, the eyes' included, was 40 % of a frame.
static func round_segments(radius: float) -> int:
	var pixels := maxf(radius * PIXELS_PER_METRE, OUTLINE_PIXELS * 2.0)
	return clampi(ceili(PI / acos(1.0 - OUTLINE_PIXELS / pixels)), 8, 64)


static func sphere(radius: float, material: Material) -> SphereMesh:
	var mesh := SphereMesh.new()
	mesh.radius = radius
	mesh.height = 2.0 * radius
	mesh.radial_segments = round_segments(radius)
	mesh.rings = floori(mesh.radial_segments / 2.0)
	mesh.material = material
	return mesh


## A capsule from `from` to `to` (in `parent`'s space), added to `parent`.
static func capsule(
	parent: Node3D, from: Vector3, to: Vector3, radius: float, material: Material
) -> MeshInstance3D:
	var mesh := CapsuleMesh.new()
	mesh.radius = radius
	mesh.height = (to - from).length() + 2.0 * radius
	mesh.radial_segments = round_segments(radius)
	# Rings per end cap, a quarter circle each: the same step as around.
	mesh.rings = floori(mesh.radial_segments / 4.0) + 1
	mesh.material = material
	var instance := MeshInstance3D.new()
	instance.mesh = mesh
	# The capsule's axis is Y; turn it onto from -> to.
	instance.basis = Basis(Quaternion(Vector3.UP, (to - from).normalized()))
	instance.position = (from + to) / 2.0
	parent.add_child(instance)
	return instance


## A cone or cylinder along Y, `height` tall.
static func cone(
	top_radius: float, bottom_radius: float, height: float, material: Material
) -> CylinderMesh:
	var mesh := CylinderMesh.new()
	mesh.top_radius = top_radius
	mesh.bottom_radius = bottom_radius
	mesh.height = height
	mesh.radial_segments = round_segments(maxf(top_radius, bottom_radius))
	mesh.rings = 0  # straight sides: no rings between the ends
	mesh.material = material
	return mesh
