extends RefCounted
## The plain materials and primitive shapes the demo's props and figures are made of.


static func surface(color: Color, roughness: float) -> StandardMaterial3D:
	var material := StandardMaterial3D.new()
	material.albedo_color = color
	material.roughness = roughness
	return material


static func sphere(radius: float, material: Material) -> SphereMesh:
	var mesh := SphereMesh.new()
	mesh.radius = radius
	mesh.height = 2.0 * radius
	mesh.material = material
	return mesh


## A capsule from `from` to `to` (in `parent`'s space), added to `parent`.
static func capsule(
	parent: Node3D, from: Vector3, to: Vector3, radius: float, material: Material
) -> MeshInstance3D:
	var mesh := CapsuleMesh.new()
	mesh.radius = radius
	mesh.height = (to - from).length() + 2.0 * radius
	mesh.material = material
	var instance := MeshInstance3D.new()
	instance.mesh = mesh
	# The capsule's axis is Y; turn it onto from -> to.
	instance.basis = Basis(Quaternion(Vector3.UP, (to - from).normalized()))
	instance.position = (from + to) / 2.0
	parent.add_child(instance)
	return instance
