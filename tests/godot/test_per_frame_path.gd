extends "modifier_test_case.gd"
## The per-frame contract in the running engine: once a source plays, a modifier's frames and its
## MIDI input allocate nothing and take no lock in Cadenza's code, whatever drives the gestures.
## Counted by the Linux debug library (MusicGestureModifier3D.get_frame_counters()); Godot's own
## calls are not counted.

const WARM_UP_FRAMES := 20  # the source found, the analysis joined, the model's first predictions
const MEASURED_FRAMES := 60
const AUDIO_SECONDS := 1.0  # of music heard while measured: sources on the audio clock


func _counting() -> bool:
	if MusicGestureModifier3D.get_frame_counters().costs_counted:
		return true
	# The sanitizer builds own malloc, and only Linux debug libraries count.
	assert_true(
		OS.get_environment("CADENZA_SANITIZER") != "" or OS.get_name() != "Linux",
		"the Linux debug library counts its frames' allocations"
	)
	return false


## The allocations and locks of the frames `step` runs, each call one frame: MEASURED_FRAMES of
## them, and at least `seconds` of the clock for sources the audio server plays in real time.
func _cost_of_frames(step: Callable, seconds := 0.0) -> Dictionary:
	for frame in WARM_UP_FRAMES:
		await step.call()
	var before: Dictionary = MusicGestureModifier3D.get_frame_counters()
	var started := Time.get_ticks_msec()
	var frames := 0
	while frames < MEASURED_FRAMES or Time.get_ticks_msec() - started < seconds * 1000.0:
		await step.call()
		frames += 1
	var after: Dictionary = MusicGestureModifier3D.get_frame_counters()
	return {
		"allocations": after.allocations - before.allocations,
		"locks": after.locks - before.locks,
		"frames": frames,
	}


func _frame() -> void:
	await get_tree().process_frame


func _assert_free(cost: Dictionary, what: String) -> void:
	assert_eq(cost.allocations, 0, "allocations in %d frames %s" % [cost.frames, what])
	assert_eq(cost.locks, 0, "locks in %d frames %s" % [cost.frames, what])


func _with_model(modifier: MusicGestureModifier3D) -> MusicGestureModifier3D:
	modifier.model = load("res://addons/cadenza/models/default.onnx")
	return modifier


## A bone's angles frame by frame, to show the frames measured moved the body.
func _watch(modifier: MusicGestureModifier3D, bone := "Head") -> Array[float]:
	var skeleton := modifier.get_parent() as Skeleton3D
	var head := skeleton.find_bone(bone)
	var turns: Array[float] = []
	skeleton.skeleton_updated.connect(
		func(): turns.append(skeleton.get_bone_pose_rotation(head).get_angle())
	)
	return turns


func _assert_moved(turns: Array[float], what: String, bone := "the head") -> void:
	assert_true(turns.max() - turns.min() > deg_to_rad(0.1), "%s moved %s" % [bone, what])


func test_frames_without_a_source_allocate_and_lock_nothing() -> void:
	if not _counting():
		return
	var modifier := _with_model(_rigged())
	var turns := _watch(modifier, "Chest")
	_assert_free(await _cost_of_frames(_frame, AUDIO_SECONDS), "breathing alone, with the model")
	_assert_moved(turns, "breathing", "the chest")


func test_frames_of_a_playing_stream_allocate_and_lock_nothing() -> void:
	if not _counting():
		return
	for kind in ["AudioStreamPlayer", "AudioStreamPlayer3D"]:
		var player: Node = ClassDB.instantiate(kind)
		player.stream = _clicks
		add_child_autofree(player)
		var modifiers: Array[MusicGestureModifier3D] = [_with_model(_rigged()), _rigged()]
		for modifier in modifiers:
			modifier.source = modifier.get_path_to(player)
		var turns := _watch(modifiers[0])
		player.play()
		_assert_free(await _cost_of_frames(_frame, AUDIO_SECONDS), "of a stream on an " + kind)
		_assert_moved(turns, "to the stream on an " + kind)
		player.stop()


func test_frames_of_live_audio_allocate_and_lock_nothing() -> void:
	if not _counting():
		return
	AudioServer.add_bus()
	var bus := AudioServer.bus_count - 1
	AudioServer.set_bus_name(bus, "CadenzaFrames")
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	player.bus = "CadenzaFrames"
	add_child_autofree(player)
	var modifier := _with_model(_rigged())
	modifier.bus = "CadenzaFrames"  # the bus's capture, analysed as it is heard
	var turns := _watch(modifier)
	player.play()
	_assert_free(await _cost_of_frames(_frame, AUDIO_SECONDS), "of a bus heard live")
	_assert_moved(turns, "to the bus")
	modifier.get_parent().free()
	AudioServer.remove_bus(AudioServer.get_bus_index("CadenzaFrames"))


func test_frames_and_input_of_live_midi_allocate_and_lock_nothing() -> void:
	if not _counting():
		return
	var modifier := _with_model(_rigged())
	modifier.midi_input = true
	var turns := _watch(modifier)
	var played := [0]
	var play_and_step := func():
		if played[0] % 4 == 0:  # a note every fourth frame, each let go four frames later
			MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_OFF, 60 + (played[0] / 4 + 7) % 8)
			MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, 60 + (played[0] / 4) % 8, 100)
		played[0] += 1
		await get_tree().process_frame
	_assert_free(await _cost_of_frames(play_and_step), "of live MIDI notes")
	_assert_moved(turns, "to the notes")
