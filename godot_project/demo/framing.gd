extends Node
## Records where the pianist's 14 joints are on screen, frame by frame, for --framing: a check that
## the camera frames the upper body, and data for tools that follow the pianist in a video. Writes
## JSON: {"size": [w, h], "joints": [names], "frames": [[[x, y] per joint] per frame]}, pixels
## from the top left, as posed with the gestures; one frame per rendered frame (under the movie
## writer, one per frame of the video).

var _skeleton: Skeleton3D
var _camera: Camera3D
var _joints := CadenzaHumanoid.joint_names()
var _frames: Array = []
var _last_frame := -1


func watch(skeleton: Skeleton3D, camera: Camera3D) -> void:
	_skeleton = skeleton
	_camera = camera
	# While the skeleton signals its update its bones hold the pose with the gestures.
	skeleton.skeleton_updated.connect(_record)


## The frames recorded so far.
func frames() -> Array:
	return _frames


## Writes what was recorded to `path`; returns OK or the error after saying why.
func save(path: String) -> Error:
	var file := FileAccess.open(path, FileAccess.WRITE)
	if file == null:
		push_error("demo: cannot write the framing to %s" % path)
		return FileAccess.get_open_error()
	var size := _camera.get_viewport().get_visible_rect().size
	var data := {"size": [size.x, size.y], "joints": Array(_joints), "frames": _frames}
	file.store_string(JSON.stringify(data))
	return OK


func _record() -> void:
	var frame := Engine.get_process_frames()
	if frame == _last_frame:
		return
	_last_frame = frame
	var points := []
	for joint in _joints:
		var posed := _skeleton.get_bone_global_pose(_skeleton.find_bone(joint)).origin
		var pixel := _camera.unproject_position(_skeleton.global_transform * posed)
		points.append([snappedf(pixel.x, 0.1), snappedf(pixel.y, 0.1)])
	_frames.append(points)
