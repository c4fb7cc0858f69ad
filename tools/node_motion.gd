extends SceneTree
## The joint positions the node makes for a piece of music: a MusicGestureModifier3D on Cadenza's
## canonical humanoid moves to the music (the procedural gestures and the learned model, blended
## as the node blends them), and every frame's 14 joint positions are read back from the posed
## skeleton.
##
##   godot --headless --path godot_project -s ../tools/node_motion.gd -- MUSIC OUT [--fps N]
##         [--profile NAME] [--model PATH|none] [--path audio|file|live]
##         [--dynamics relative|absolute]
##
## MUSIC: a .wav, .ogg or .mp3 file (path `audio`, the default for audio), or a .mid file played on
## path `file` (the default for MIDI) or `live`:
## - audio, file: the node's bake (bake_animation) of the stream or of the MidiSequence (the file's
##   symbolic analysis, beats from the notes), every key's pose composed by forward kinematics;
## - live: the file played through Input.parse_input_event at its own times (MidiFilePlayer) to the
##   modifier with midi_input on, as an instrument would play it; game time is stepped by hand,
##   1 / fps a frame (the player first, then the skeleton's modifiers), and the joints are read from
##   the skeleton each frame, while the modification shows. Frame 0 (nothing played) is the rest.
## OUT: float32 values, frames x 14 joints x 3 (metres, skeleton space, in
## CadenzaHumanoid.joint_names() order), written whole or not at all; frame k is at k / fps seconds,
## floor(length x fps) + 1 frames on every path. Defaults: 30 fps, the `normal` preset, the demo's
## model (the shipped default), the preset's dynamics (--dynamics absolute: the envelope's dBFS and
## the velocities as they are, not the performance's own range). Exit code 0, or 2 with the reason.

const PRESETS := "res://addons/cadenza/presets/%s.tres"
const DEFAULT_MODEL := "res://addons/cadenza/models/default.onnx"
const MidiFilePlayer := preload("res://addons/cadenza/midi_file_player.gd")


func _initialize() -> void:
	_main()


func _main() -> void:
	var error: String = await _run(OS.get_cmdline_user_args())
	if not error.is_empty():
		printerr("node_motion: " + error)
	quit(0 if error.is_empty() else 2)


func _run(args: PackedStringArray) -> String:
	var options := {
		"--fps": "30",
		"--profile": "normal",
		"--model": DEFAULT_MODEL,
		"--path": "",
		"--dynamics": ""
	}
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
		return (
			"usage: -- MUSIC OUT [--fps N] [--profile NAME] [--model PATH|none]"
			+ " [--path audio|file|live] [--dynamics relative|absolute]"
		)
	var fps := int(options["--fps"])
	if fps < 1 or fps > 1000:
		return "--fps %s: expected 1..1000" % options["--fps"]
	var midi: bool = paths[0].get_extension().to_lower() in ["mid", "midi"]
	var path: String = (
		options["--path"] if options["--path"] != "" else ("file" if midi else "audio")
	)
	if path not in (["file", "live"] if midi else ["audio"]):
		return (
			"--path %s: a %s plays on %s"
			% [path, "MIDI file" if midi else "stream", "file or live" if midi else "audio"]
		)
	var music: RefCounted = _load_midi(paths[0]) if midi else _load_music(paths[0])
	if music == null:
		return "cannot read %s as .wav, .ogg, .mp3 or .mid" % paths[0]
	var profile_path: String = PRESETS % options["--profile"]
	if not ResourceLoader.exists(profile_path):
		return "no preset '%s' (%s)" % [options["--profile"], profile_path]

	if options["--dynamics"] not in ["", "relative", "absolute"]:
		return "--dynamics %s: expected relative or absolute" % options["--dynamics"]

	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, 1.75)
	var modifier := MusicGestureModifier3D.new()
	var profile: GestureProfile = load(profile_path).duplicate()
	if options["--dynamics"] != "":
		profile.dynamics_relative = 1.0 if options["--dynamics"] == "relative" else 0.0
	modifier.profile = profile
	if options["--model"] != "none":
		modifier.set("model", options["--model"])  # any file's path, read now
	skeleton.add_child(modifier)
	root.add_child(skeleton)
	var positions := PackedFloat32Array()
	if path == "live":
		positions = await _played_live(skeleton, modifier, paths[0], music.get_duration(), fps)
	else:
		var animation: Animation = modifier.bake_animation(music, fps)
		if animation == null:
			skeleton.free()
			return "the bake failed (see the errors above)"
		positions = _joint_positions(skeleton, animation)
	skeleton.free()
	if positions.is_empty():
		return "no frame was recorded"
	return _write_whole(paths[1], positions.to_byte_array())


func _load_midi(path: String) -> MidiSequence:
	var sequence := MidiSequence.new()
	return sequence if sequence.load(path) == OK and sequence.get_event_count() > 0 else null


func _load_music(path: String) -> AudioStream:
	match path.get_extension().to_lower():
		"wav":
			return AudioStreamWAV.load_from_file(path)
		"ogg":
			return AudioStreamOggVorbis.load_from_file(path)
		"mp3":
			return AudioStreamMP3.load_from_file(path)
	return null


## The file played live to the modifier (midi_input on), a frame every 1 / fps s of game time: the
## events due by a frame's time are sent (and flushed to _input) before the frame is processed, as
## Godot hands over the MIDI that came in during the frame before. The joints of every frame, read
## when the skeleton has been modified (skeleton_updated); frame 0 is the rest pose.
func _played_live(
	skeleton: Skeleton3D, modifier: MusicGestureModifier3D, file: String, length: float, fps: int
) -> PackedFloat32Array:
	skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	modifier.midi_input = true
	var player := MidiFilePlayer.new()
	player.process_mode = Node.PROCESS_MODE_DISABLED  # advanced by hand, with the skeleton
	root.add_child(player)
	player.path = file
	var joints := _joint_bones(skeleton)
	var positions := PackedFloat32Array()
	for joint in joints:
		var origin := skeleton.get_bone_global_rest(joint).origin
		positions.append_array([origin.x, origin.y, origin.z])
	var latest := [PackedFloat32Array()]
	skeleton.skeleton_updated.connect(
		func():
			var frame := PackedFloat32Array()
			for joint in joints:
				var origin := skeleton.get_bone_global_pose(joint).origin
				frame.append_array([origin.x, origin.y, origin.z])
			latest[0] = frame
	)
	# Input parsed before the main loop's first iteration (here, still in _initialize) never reaches
	# _input: the first frame's events, the piece's first note or chord, would be lost, and with
	# them one turn of the note pulse, so every later stroke went the other way.
	await process_frame
	player.play()
	for frame in range(1, int(floor(length * fps)) + 1):
		latest[0] = PackedFloat32Array()
		player.advance(1.0 / fps)
		skeleton.advance(1.0 / fps)
		await process_frame
		if latest[0].is_empty():
			player.free()
			return PackedFloat32Array()
		positions.append_array(latest[0])
	player.stop()
	player.free()
	return positions


func _joint_bones(skeleton: Skeleton3D) -> Array[int]:
	var joints: Array[int] = []
	for name in CadenzaHumanoid.joint_names():
		joints.append(skeleton.find_bone(name))
	return joints


## Every key's pose, composed from the root down (forward kinematics over the skeleton's rests), as
## the 14 joints' skeleton-space positions.
func _joint_positions(skeleton: Skeleton3D, animation: Animation) -> PackedFloat32Array:
	var track_of := {}
	for t in animation.get_track_count():
		var bone := skeleton.find_bone(str(animation.track_get_path(t)).get_slice(":", 1))
		track_of[[bone, animation.track_get_type(t)]] = t
	var joints := _joint_bones(skeleton)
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
