extends "modifier_test_case.gd"
## On Linux, Godot's MIDI input calls libasound, which only its ALSA and PulseAudio audio drivers
## load: opening the MIDI inputs under the Dummy driver (--headless, as this runner runs Godot)
## crashes Godot's official Linux builds. With midi_input on, the modifier then leaves them closed,
## its configuration warning says why no input is connected, and notes sent through Input still
## move the character. A suite of its own: the inputs are opened (or not) once a process.


func test_under_the_dummy_audio_driver_midi_stays_closed_says_why_and_notes_still_move() -> void:
	assert_eq(OS.get_name(), "Linux", "the runner runs Godot on Linux")
	assert_eq(AudioServer.get_driver_name(), "Dummy", "the runner runs Godot headless")
	var modifiers: Array[MusicGestureModifier3D] = [_rigged(), _rigged()]
	for modifier in modifiers:
		modifier.midi_input = true
	var warnings := modifiers[0]._get_configuration_warnings()
	assert_eq(warnings.size(), 1, str(warnings))
	if warnings.size() == 1:
		assert_true("not opened under the Dummy audio driver" in warnings[0], warnings[0])
	var skeleton := modifiers[0].get_parent() as Skeleton3D
	skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	var onsets := [0]
	modifiers[0].onset.connect(func(_strength): onsets[0] += 1)
	for frame in 30:
		if frame == 10:
			MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, 67, 110)
			Input.flush_buffered_events()
		skeleton.advance(1.0 / 60.0)
		await get_tree().process_frame
	assert_eq(onsets[0], 1, "the note sent through Input reached the modifier")
