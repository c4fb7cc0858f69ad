extends "modifier_test_case.gd"
## MusicGestureModifier3D listening live: to an AudioStreamPlayer as it plays, to an audio bus
## through the capture the modifier owns, to a player of a stream without a length, and to MIDI.


func test_plays_live_with_an_audio_player_and_reports_beats() -> void:
	var modifier := _rigged()
	var skeleton := modifier.get_parent() as Skeleton3D
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	skeleton.add_child(player)
	modifier.source = modifier.get_path_to(player)
	assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
	var beats: Array = []
	modifier.beat.connect(func(index, strength): beats.append([index, strength]))
	var head := skeleton.find_bone("Head")
	var turns: Array[float] = []
	skeleton.skeleton_updated.connect(
		func(): turns.append(skeleton.get_bone_pose_rotation(head).get_angle())
	)
	player.play()
	await get_tree().create_timer(3.0).timeout
	player.stop()
	assert_true(beats.size() >= 2, "beats heard: %s" % [beats])
	for k in range(1, beats.size()):
		assert_eq(beats[k][0], beats[k - 1][0] + 1, "beats are counted")
	assert_true(turns.max() - turns.min() > deg_to_rad(0.5), "the head moved")
	assert_true(modifier.get_features()["tempo"] > 60.0, str(modifier.get_features()["tempo"]))


## A bus of its own for a test, removed again when the test ends.
func _test_bus(name: String) -> int:
	AudioServer.add_bus()
	var index := AudioServer.bus_count - 1
	AudioServer.set_bus_name(index, name)
	return index


func _remove_bus(name: String) -> void:
	AudioServer.remove_bus(AudioServer.get_bus_index(name))


## Plays for `seconds` and returns the beats signalled and the Head's angle range.
func _listen(modifier: MusicGestureModifier3D, seconds: float, feed := Callable()) -> Dictionary:
	var skeleton := modifier.get_parent() as Skeleton3D
	var heard := {"beats": [], "turns": []}
	modifier.beat.connect(func(index, strength): heard.beats.append([index, strength]))
	var head := skeleton.find_bone("Head")
	skeleton.skeleton_updated.connect(
		func(): heard.turns.append(skeleton.get_bone_pose_rotation(head).get_angle())
	)
	var until := Time.get_ticks_msec() + int(seconds * 1000.0)
	while Time.get_ticks_msec() < until:
		if feed.is_valid():
			feed.call()
		await get_tree().process_frame
	return heard


func test_listens_live_to_a_bus_through_a_capture_it_owns() -> void:
	var bus := _test_bus("CadenzaMusic")
	var modifier := _rigged()
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	player.bus = "CadenzaMusic"
	add_child_autofree(player)
	modifier.bus = "CadenzaMusic"  # no source: the bus is listened to, whatever plays on it
	assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
	player.play()
	var heard := await _listen(modifier, 3.0)
	assert_eq(AudioServer.get_bus_effect_count(bus), 1, "one capture added")
	assert_true(AudioServer.get_bus_effect(bus, 0) is AudioEffectCapture)
	assert_true(heard.beats.size() >= 2, "beats heard: %s" % [heard.beats])
	for k in range(1, heard.beats.size()):
		assert_eq(heard.beats[k][0], heard.beats[k - 1][0] + 1, "beats are counted")
	assert_true(heard.turns.max() - heard.turns.min() > deg_to_rad(0.5), "the head moved")
	var tempo: float = modifier.get_features()["tempo"]
	assert_true(absf(tempo - BPM) < 3.0, "tempo %f from the live capture" % tempo)
	modifier.get_parent().free()
	assert_eq(AudioServer.get_bus_effect_count(bus), 0, "the capture leaves with its last listener")
	_remove_bus("CadenzaMusic")


func test_a_player_of_a_stream_without_length_is_captured_from_its_bus() -> void:
	var bus := _test_bus("CadenzaLive")
	var first := _rigged()
	var second := _rigged()  # another character on the same music: one analysis, one capture
	var generator := AudioStreamGenerator.new()
	generator.mix_rate = ClickTrack.RATE
	var player := AudioStreamPlayer.new()
	player.stream = generator
	player.bus = "CadenzaLive"
	add_child_autofree(player)
	for modifier in [first, second]:
		modifier.source = modifier.get_path_to(player)
		assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
	player.play()
	# The data read once: AudioStreamWAV.data copies the whole stream (882 KB) on every read, which
	# per sample took 10 s plain and far over 600 s under the sanitizers (the suite's old "hang").
	var data := _clicks.data
	var samples := PackedVector2Array()
	samples.resize(data.size() / 2)
	for k in samples.size():
		var value := data.decode_s16(k * 2) / 32768.0
		samples[k] = Vector2(value, value)
	var playback: AudioStreamGeneratorPlayback = player.get_stream_playback()
	var fed := [0]
	var feed := func():
		var count := mini(playback.get_frames_available(), samples.size() - fed[0])
		playback.push_buffer(samples.slice(fed[0], fed[0] + count))
		fed[0] += count
	var heard := await _listen(first, 3.0, feed)
	assert_eq(AudioServer.get_bus_effect_count(bus), 1, "one capture for both characters")
	assert_true(heard.beats.size() >= 2, "beats heard: %s" % [heard.beats])
	assert_true(heard.turns.max() - heard.turns.min() > deg_to_rad(0.5), "the head moved")
	assert_eq(first.get_features()["tempo"], second.get_features()["tempo"], "one analysis")
	player.stop()
	await get_tree().process_frame
	assert_eq(AudioServer.get_bus_effect_count(bus), 0, "no capture once the player stops")
	_remove_bus("CadenzaLive")


func test_live_sources_it_cannot_use_are_reported() -> void:
	var modifier := _rigged()
	modifier.bus = "NoSuchBus"
	assert_has(modifier._get_configuration_warnings(), "There is no audio bus 'NoSuchBus'.")
	expect_engine_error("cannot listen to bus 'NoSuchBus'")
	for frame in 5:  # said once, not every frame
		await get_tree().process_frame
	var warnings: PackedStringArray = modifier._get_configuration_warnings()
	assert_eq(
		warnings,
		PackedStringArray(["Live audio is not listened to: there is no audio bus 'NoSuchBus'."])
	)
	_test_bus("NoSuchBus")  # made after all: listened to from the next frame on
	await get_tree().process_frame
	await get_tree().process_frame
	assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
	assert_eq(AudioServer.get_bus_effect_count(AudioServer.get_bus_index("NoSuchBus")), 1)
	var player := AudioStreamPlayer.new()
	player.stream = AudioStreamMicrophone.new()
	modifier.get_parent().add_child(player)
	modifier.source = modifier.get_path_to(player)
	warnings = modifier._get_configuration_warnings()
	var text := "\n".join(warnings)
	assert_true("bus is not listened to" in text, text)
	assert_true("audio input is off" in text, text)
	modifier.get_parent().free()
	_remove_bus("NoSuchBus")


func test_live_midi_notes_drive_the_gestures() -> void:
	var modifier := _rigged()
	modifier.midi_input = true
	var listener := _rigged()  # a second character: the inputs are opened once, without an error
	listener.midi_input = true
	var listener_onsets := [0]
	listener.onset.connect(func(_strength): listener_onsets[0] += 1)
	var warnings := modifier._get_configuration_warnings()
	if OS.get_connected_midi_inputs().is_empty():  # MIDI counts as a source, but none is plugged in
		assert_eq(warnings.size(), 1, str(warnings))
		assert_true("no MIDI input is connected" in warnings[0], str(warnings))
	else:
		assert_eq(warnings, PackedStringArray(), "MIDI counts as a source")
	var onsets := [0]
	modifier.onset.connect(func(_strength): onsets[0] += 1)
	# Stepped frame by frame (the live notes' clock is the frames' delta): 2.5 s at 60 fps.
	var skeletons: Array[Skeleton3D] = [modifier.get_parent(), listener.get_parent()]
	var frames := [0]
	var played := [0]
	var play := func(_delta: float):
		if frames[0] % 15 == 0:  # a note every quarter second
			MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, 60 + played[0] % 8, 100)
			Input.flush_buffered_events()
			played[0] += 1
		frames[0] += 1
	await step_skeletons(skeletons, 2.5, play)
	assert_true(onsets[0] >= played[0] - 2, "%d onsets for %d notes" % [onsets[0], played[0]])
	assert_eq(listener_onsets[0], onsets[0], "every character hears every note")
	var pitch: float = modifier.get_features()["pitch"]
	assert_true(pitch >= 60.0 and pitch <= 67.0, "melody pitch %f" % pitch)
	modifier.midi_input = false
	assert_eq(modifier._get_configuration_warnings().size(), 1, "no source again")
