extends SceneTree
## The joint positions the node makes for a piece of music: a MusicGestureModifier3D on Cadenza's
## canonical humanoid bakes the music (the procedural gestures and the learned model, blended as the
## node blends them), and every frame's 14 joint positions are read back from the posed skeleton.
##
##   godot --headless --path godot_project -s ../tools/node_motion.gd -- MUSIC OUT [--fps N]
##         [--profile NAME] [--model PATH|none]
##
## MUSIC: a .wav, .ogg or .mp3 file. OUT: float32 values, frames x 14 joints x 3 (metres, skeleton
## space, in CadenzaHumanoid.joint_names() order), written whole or not at all. Defaults: 30 fps, the
## `normal` preset, the demo's model (the shipped default). Exit code 0, or 2 with the reason.

const PRESETS := "res://addons/cadenza/presets/%s.tres"
const DEFAULT_MODEL := "res://addons/cadenza/models/default.onnx"


func _initialize() -> void:
	var error := _run(OS.get_cmdline_user_args())
	if not error.is_empty():
		printerr("node_motion: " + error)
	quit(0 if error.is_empty() else 2)


func _run(args: PackedStringArray) -> String:
	var options := {"--fps": "30", "--profile": "normal", "--model": DEFAULT_MODEL}
	var paths: Array[String] = []
	var i := 0
	while i < args.size():
		if options.has(args[i]) and i + 1 < args.size():
			options[args[i]] = args[i + 1]
			i += 2
		else:
			paths.append(args[i])
			i += 1
	if paths.size() != 2:
		return "usage: -- MUSIC OUT [--fps N] [--profile NAME] [--model PATH|none]"
	var fps := int(options["--fps"])
	if fps < 1 or fps > 1000:
		return "--fps %s: expected 1..1000" % options["--fps"]
	var stream := _load_music(paths[0])
	if stream == null:
		return "cannot read %s as .wav, .ogg or .mp3" % paths[0]
	var profile_path: String = PRESETS % options["--profile"]
	if not ResourceLoader.exists(profile_path):
		return "no preset '%s' (%s)" % [options["--profile"], profile_path]

	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, 1.75)
	var modifier := MusicGestureModifier3D.new()
	modifier.profile = load(profile_path)
	if options["--model"] != "none":
		modifier.model = options["--model"]
	skeleton.add_child(modifier)
	root.add_child(skeleton)
	var animation: Animation = modifier.bake_animation(stream, fps)
	if animation == null:
		return "the bake failed (see the errors above)"
	var positions := _joint_positions(skeleton, animation)
	skeleton.free()
	return _write_whole(paths[1], positions.to_byte_array())


func _load_music(path: String) -> AudioStream:
	match path.get_extension().to_lower():
		"wav":
			return AudioStreamWAV.load_from_file(path)
		"ogg":
			return AudioStreamOggVorbis.load_from_file(path)
		"mp3":
			return AudioStreamMP3.load_from_file(path)
	return null


## Every key's pose, composed from the root down (forward kinematics over the skeleton's rests), as
## the 14 joints' skeleton-space positions.
func _joint_positions(skeleton: Skeleton3D, animation: Animation) -> PackedFloat32Array:
	var track_of := {}
	for t in animation.get_track_count():
		var bone := skeleton.find_bone(str(animation.track_get_path(t)).get_slice(":", 1))
		track_of[[bone, animation.track_get_type(t)]] = t
	var joints: Array[int] = []
	for name in CadenzaHumanoid.joint_names():
		joints.append(skeleton.find_bone(name))
	var positions := PackedFloat32Array()
	for key in animation.track_get_key_count(0):
		var globals: Array[Transform3D] = []
		for bone in skeleton.get_bone_count():  # parents come before their children
			var local := skeleton.get_bone_rest(bone)
			var rotation_track = track_of.get([bone, Animation.TYPE_ROTATION_3D])
			var position_track = track_of.get([bone, Animation.TYPE_POSITION_3D])
			if rotation_track != null:
				local.basis = Basis(animation.track_get_key_value(rotation_track, key))
			if position_track != null:
				local.origin = animation.track_get_key_value(position_track, key)
			var parent := skeleton.get_bone_parent(bone)
			globals.append(local if parent < 0 else globals[parent] * local)
		for joint in joints:
			positions.append_array(
				[globals[joint].origin.x, globals[joint].origin.y, globals[joint].origin.z]
			)
	return positions


func _write_whole(path: String, bytes: PackedByteArray) -> String:
	var partial := path + ".partial"
	var file := FileAccess.open(partial, FileAccess.WRITE)
	if file == null:
		return "cannot write %s (%s)" % [partial, error_string(FileAccess.get_open_error())]
	file.store_buffer(bytes)
	file.close()
	if DirAccess.rename_absolute(partial, path) != OK:
		DirAccess.remove_absolute(partial)
		return "cannot move %s to %s" % [partial, path]
	return ""
