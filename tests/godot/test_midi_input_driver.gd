extends "modifier_test_case.gd"
## On Linux, Godot's MIDI input calls libasound, which only its ALSA and PulseAudio audio drivers
## load: opening the MIDI inputs under the Dummy driver (--headless, as this runner runs Godot)
## crashes Godot's official Linux builds. With midi_input on, the modifier then leaves them closed
## and says so once, and notes sent through Input still move the character. A suite of its own: the
## inputs are opened (or not) once a process, by the first modifier that takes MIDI.


## Collects the warnings Godot prints, from whichever thread.
class Warnings:
	extends Logger
	var messages: Array[String] = []
	var _mutex := Mutex.new()

	func _log_error(
		_function: String,
		_file: String,
		_line: int,
		code: String,
		rationale: String,
		_editor_notify: bool,
		error_type: int,
		_script_backtraces: Array[ScriptBacktrace]
	) -> void:
		if error_type == ERROR_TYPE_WARNING:
			_mutex.lock()
			messages.append(code + " " + rationale)
			_mutex.unlock()


func test_under_the_dummy_audio_driver_midi_stays_closed_says_so_once_and_notes_still_move(
) -> void:
	assert_eq(OS.get_name(), "Linux", "the runner runs Godot on Linux")
	assert_eq(AudioServer.get_driver_name(), "Dummy", "the runner runs Godot headless")
	var warnings := Warnings.new()
	OS.add_logger(warnings)
	var modifiers: Array[MusicGestureModifier3D] = [_rigged(), _rigged()]
	for modifier in modifiers:
		modifier.midi_input = true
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
	OS.remove_logger(warnings)
	var about_midi := warnings.messages.filter(
		func(message: String) -> bool: return "MIDI instruments are not opened" in message
	)
	assert_eq(about_midi.size(), 1, "said once for both modifiers: %s" % [warnings.messages])
	if about_midi.size() == 1:
		assert_true("Dummy" in about_midi[0], "names the driver: %s" % about_midi[0])
	assert_eq(onsets[0], 1, "the note sent through Input reached the modifier")
