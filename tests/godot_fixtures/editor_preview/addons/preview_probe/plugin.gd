@tool
extends EditorPlugin
## Opens stage.tscn in the editor, gives its skeleton humanoid bones and its player a click track,
## plays it as a designer would (the player's Playing box), and watches the Head bone: moving with
## editor_preview on, at rest with it off. Also checks that listening to a bus adds no effect to it
## in the editor. Writes what it saw as JSON to $CADENZA_PROBE_OUT and quits.

const ClickTrack := preload("res://click_track.gd")

var _angles: Array[float] = []


func _enter_tree() -> void:
	_probe.call_deferred()


func _probe() -> void:
	var report := {}
	EditorInterface.open_scene_from_path("res://stage.tscn")
	await _wait(0.5)
	var stage := EditorInterface.get_edited_scene_root()
	var skeleton: Skeleton3D = stage.get_node("Body")
	var modifier: MusicGestureModifier3D = stage.get_node("Body/Gestures")
	var player: AudioStreamPlayer = stage.get_node("Music")
	CadenzaHumanoid.build_skeleton(skeleton, 1.75)
	player.stream = ClickTrack.make(120.0, 10.0)
	var head := skeleton.find_bone("Head")
	skeleton.skeleton_updated.connect(
		func(): _angles.append(skeleton.get_bone_pose_rotation(head).get_angle())
	)
	player.playing = true
	report["preview"] = await _watch(2.5)
	report["tempo"] = modifier.get_features()["tempo"]
	modifier.editor_preview = false
	await _wait(0.3)
	report["no_preview"] = await _watch(1.0)
	report["head_without_preview"] = skeleton.get_bone_pose_rotation(head).get_angle()
	player.playing = false
	modifier.source = NodePath()
	modifier.bus = "Master"
	await _wait(0.5)
	report["master_effects"] = AudioServer.get_bus_effect_count(0)
	report["warnings"] = modifier._get_configuration_warnings()
	var out := FileAccess.open(OS.get_environment("CADENZA_PROBE_OUT"), FileAccess.WRITE)
	out.store_string(JSON.stringify(report))
	out.close()
	get_tree().quit()


func _wait(seconds: float) -> void:
	await get_tree().create_timer(seconds).timeout


## The Head's turn from rest over the next `seconds`: how many updates, the least, the most.
func _watch(seconds: float) -> Dictionary:
	_angles.clear()
	await _wait(seconds)
	return {"updates": _angles.size(), "min": _angles.min(), "max": _angles.max()}
