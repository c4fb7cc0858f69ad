extends Node
## Records where the performers are on screen, frame by frame, for --framing: a check that the
## camera frames them and that they face it, and data for tools that follow them in a video.
## Writes JSON, pixels from the top left, as posed with the gestures, one frame per rendered frame
## (under the movie writer, one per frame of the video):
##     "size": [w, h], "joints": [the 14 canonical joints' names],
##     "performers": {name: {
##         "frames": [[[x, y] per joint] per frame],
##         "nose": [[x, y] per frame]           (a point NOSE_METRES ahead of the head joint),
##         "facing": [per frame: the cosine between the way the head faces and the way to the
##                    camera; 1 full face, 0 profile, below 0 from behind]}},
##     "regions": {name: [[[left, top], [right, bottom]] per frame]} (props' screen boxes),
##     "frames": the first performer's "frames" (the pianist's), for tools that follow one.
## A performer faces +Z in its skeleton's space at rest, as both of the demo's do.

const NOSE_METRES := 0.15

var _camera: Camera3D
var _joints := CadenzaHumanoid.joint_names()
# name: {"skeleton", "bones", "head", "forward", "frames", "nose", "facing", "last"}
var _performers := {}
var _first: Dictionary  # the first performer's record: the props' boxes are taken with its frames
var _regions := {}  # name: {"corners": [global points], "boxes": []}


## Starts recording: `performers` maps a name to a MusicGestureModifier3D (its skeleton's joints,
## found through its bone map), `regions` a name to a Node3D whose meshes' box is recorded.
func watch(camera: Camera3D, performers: Dictionary, regions := {}) -> void:
	_camera = camera
	for name in performers:
		var modifier: MusicGestureModifier3D = performers[name]
		var skeleton := modifier.get_parent() as Skeleton3D
		var bones := []
		for joint in _joints:
			var bone_name: String = joint
			if modifier.bone_map:
				bone_name = modifier.bone_map.get_skeleton_bone_name(joint)
			bones.append(skeleton.find_bone(bone_name))
		var head: int = bones[_joints.find("Head")]
		var record := {
			"skeleton": skeleton,
			"bones": bones,
			"head": head,
			# The skeleton's +Z in the head bone's own axes: where the face points as it turns.
			"forward": skeleton.get_bone_global_rest(head).basis.inverse() * Vector3.BACK,
			"frames": [],
			"nose": [],
			"facing": [],
			"last": -1,
		}
		_performers[name] = record
		if _first.is_empty():
			_first = record
		# While the skeleton signals its update its bones hold the pose with the gestures.
		skeleton.skeleton_updated.connect(_record.bind(record))
	for name in regions:
		_regions[name] = {"corners": _corners(regions[name]), "boxes": []}


## The frames recorded so far of the performer `name`.
func frames(name: String) -> Array:
	return _performers[name].frames


## Writes what was recorded to `path`; returns OK or the error after saying why.
func save(path: String) -> Error:
	var file := FileAccess.open(path, FileAccess.WRITE)
	if file == null:
		push_error("demo: cannot write the framing to %s" % path)
		return FileAccess.get_open_error()
	var size := _camera.get_viewport().get_visible_rect().size
	var performers := {}
	for name in _performers:
		var record: Dictionary = _performers[name]
		performers[name] = {"frames": record.frames, "nose": record.nose, "facing": record.facing}
	var regions := {}
	for name in _regions:
		regions[name] = _regions[name].boxes
	var data := {
		"size": [size.x, size.y],
		"joints": Array(_joints),
		"performers": performers,
		"regions": regions,
		"frames": performers.values()[0].frames if performers else [],
	}
	file.store_string(JSON.stringify(data))
	return OK


func _record(record: Dictionary) -> void:
	var frame := Engine.get_process_frames()
	if frame == record.last:
		return
	record.last = frame
	var skeleton: Skeleton3D = record.skeleton
	var points := []
	for bone in record.bones:
		points.append(
			_pixel(skeleton.global_transform * skeleton.get_bone_global_pose(bone).origin)
		)
	record.frames.append(points)
	var head := skeleton.global_transform * skeleton.get_bone_global_pose(record.head)
	var forward: Vector3 = (head.basis * record.forward).normalized()
	record.nose.append(_pixel(head.origin + forward * NOSE_METRES))
	var to_camera := (_camera.global_position - head.origin).normalized()
	record.facing.append(snappedf(forward.dot(to_camera), 0.001))
	# Once a frame, with the first performer: the props' boxes as the camera sees them now.
	if is_same(record, _first):
		for region in _regions.values():
			var pixels: Array = region.corners.map(func(corner): return _pixel(corner))
			var xs: Array = pixels.map(func(p): return p[0])
			var ys: Array = pixels.map(func(p): return p[1])
			region.boxes.append([[xs.min(), ys.min()], [xs.max(), ys.max()]])


func _pixel(point: Vector3) -> Array:
	var pixel := _camera.unproject_position(point)
	return [snappedf(pixel.x, 0.1), snappedf(pixel.y, 0.1)]


## The corners of the box around every mesh under `node`, in global space.
static func _corners(node: Node3D) -> Array:
	var box := AABB()
	var first := true
	for mesh in node.find_children("*", "GeometryInstance3D", true, false):
		var part: AABB = mesh.global_transform * mesh.get_aabb()
		box = part if first else box.merge(part)
		first = false
	var corners := []
	for i in 8:
		corners.append(box.get_endpoint(i))
	return corners
