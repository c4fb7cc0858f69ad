extends Node
## The demo's --self-test: checks that the Cadenza extension loaded, plays the music for a while and
## checks that the pianist moved, then plays notes through Input as a MIDI instrument's driver
## sends them and checks the modifier heard them (the path a musician's instrument takes); and that
## the modifier had nothing to warn about (skeleton, source, model) and that no error was printed.
## Quits with 0 (pass) or 1 (fail) after one verdict line:
##     cadenza self-test: PASS (5.0 s of traumerei.wav: 14 of 14 joints moved, head 4.1°, ...)
##     cadenza self-test: FAIL (0 of 14 joints moved more than 0.5° (at least 10 must); ...)

const VERDICT := "cadenza self-test: "
# A joint counts as moved when it turned this far from the seated pose; breathing alone turns the
# chest about 2°, music a good deal more.
const MOVED_DEGREES := 0.5
# How many of the 14 canonical joints must have moved: most of the body, not breathing alone.
const MOVED_JOINTS := 10
# The live notes after the music: this many, at this tempo, of which at least MIDI_HEARD_SHARE
# must reach the modifier as onsets (the first may come before its analysis has a history).
const MIDI_NOTES := 6
const MIDI_BPM := 120.0
const MIDI_PITCHES := [60, 64, 67, 72]
const MIDI_VELOCITY := 100
const MIDI_HEARD_SHARE := 0.5
# The demo's stage starts the test within this long, or the scene did not load.
const START_SECONDS := 60.0
const EXTENSION_CLASS := "MusicGestureModifier3D"
# Named, not referenced: this autoload must compile without the extension to say it is missing.
const HUMANOID_CLASS := "CadenzaHumanoid"
const ErrorLog := preload("error_log.gd")

var _log := ErrorLog.new()
var _watching := false
var _stage: Node3D
var _seated := {}  # canonical joint -> its seated pose rotation
var _largest := {}  # canonical joint -> largest turn from it, radians
var _beats := 0
var _onsets := 0
var _midi_onsets := 0
var _started := false
var _result := {}  # what the music part found, for the verdict


func _init() -> void:
	# As the project's autoload it starts before the main scene loads, so errors loading the scene
	# are caught too.
	for arg in OS.get_cmdline_user_args():
		if arg.begins_with("--self-test"):
			_watch_errors()
	# Without the extension the stage cannot load, and Godot exits before this node is ready: say
	# so now (the exit code is Godot's 1 for a main scene that did not load).
	if _watching and not ClassDB.class_exists(EXTENSION_CLASS):
		_fail_early("the Cadenza extension did not load (no %s class)" % EXTENSION_CLASS)


func _ready() -> void:
	if not _watching:
		return
	get_tree().create_timer(START_SECONDS).timeout.connect(
		func():
			if not _started:
				_fail_early("the demo's stage did not start within %.0f s" % START_SECONDS)
	)


func _fail_early(reason: String) -> void:
	var problems := PackedStringArray([reason])
	for error in _log.take():
		problems.append(error.report)
	print(VERDICT + "FAIL (%s)" % "; ".join(problems))
	if is_inside_tree():
		get_tree().quit(1)


## Starts watching `stage`, whose pianist is seated already; the verdict comes after `seconds`.
func run(stage: Node3D, seconds: float) -> void:
	_watch_errors()
	_started = true
	_stage = stage
	var skeleton: Skeleton3D = stage.skeleton
	for joint in ClassDB.class_call_static(HUMANOID_CLASS, "joint_names"):
		_seated[joint] = skeleton.get_bone_pose_rotation(skeleton.find_bone(joint))
		_largest[joint] = 0.0
	stage.modifier.beat.connect(func(_index, _strength): _beats += 1)
	stage.modifier.onset.connect(_count_onset)
	# Read while the gestures are applied: the skeleton puts its own pose back after each frame.
	stage.modifier.modification_processed.connect(_measure)
	get_tree().create_timer(seconds).timeout.connect(_play_notes.bind(seconds))


func _watch_errors() -> void:
	if not _watching:
		OS.add_logger(_log)
		_watching = true


func _measure() -> void:
	var skeleton: Skeleton3D = _stage.skeleton
	for joint in _seated:
		var now := skeleton.get_bone_pose_rotation(skeleton.find_bone(joint))
		_largest[joint] = maxf(_largest[joint], (_seated[joint].inverse() * now).get_angle())


func _count_onset(_strength: float) -> void:
	if _result.is_empty():
		_onsets += 1
	else:
		_midi_onsets += 1


## After the music: it stops, and notes come through Input as a MIDI driver sends them.
func _play_notes(seconds: float) -> void:
	var music: AudioStreamPlayer = _stage.music
	_result.heard = music.get_playback_position() if music.playing else 0.0
	music.stop()
	var period := 60.0 / MIDI_BPM
	for index in MIDI_NOTES:
		var pitch: int = MIDI_PITCHES[index % MIDI_PITCHES.size()]
		MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, pitch, MIDI_VELOCITY)
		await get_tree().create_timer(period * 0.5).timeout
		MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_OFF, pitch)
		await get_tree().create_timer(period * 0.5).timeout
	_finish(seconds)


func _finish(seconds: float) -> void:
	var music: AudioStreamPlayer = _stage.music
	var heard: float = _result.heard
	OS.remove_logger(_log)
	_watching = false
	var moved := 0
	for joint in _largest:
		moved += int(rad_to_deg(_largest[joint]) > MOVED_DEGREES)
	var problems := PackedStringArray()
	if moved < MOVED_JOINTS:
		problems.append(
			(
				"%d of %d joints moved more than %.1f° (at least %d must)"
				% [moved, _largest.size(), MOVED_DEGREES, MOVED_JOINTS]
			)
		)
	if heard < seconds * 0.5:
		problems.append("the music did not play (heard %.1f s of %.1f)" % [heard, seconds])
	if _midi_onsets < ceili(MIDI_NOTES * MIDI_HEARD_SHARE):
		problems.append(
			(
				"the modifier heard %d of %d live MIDI notes (at least %d must)"
				% [_midi_onsets, MIDI_NOTES, ceili(MIDI_NOTES * MIDI_HEARD_SHARE)]
			)
		)
	var model: Resource = _stage.modifier.model
	if model == null:
		problems.append("the pianist has no gesture model")
	for warning in _stage.modifier._get_configuration_warnings():
		problems.append("modifier warning: " + warning)
	var errors := _log.take()
	for error in errors:
		problems.append(error.report)
	var music_name: String = music.stream.resource_path.get_file() if music.stream else "nothing"
	var summary := (
		(
			"%.1f s of %s: %d of %d joints moved, head %.1f°, %d beats, %d onsets; %d of %d"
			+ " live MIDI notes heard; model %s; MIDI inputs: %s; %d errors"
		)
		% [
			seconds,
			music_name if music_name != "" else "generated music",
			moved,
			_largest.size(),
			rad_to_deg(_largest["Head"]),
			_beats,
			_onsets,
			_midi_onsets,
			MIDI_NOTES,
			model.model_name if model else "none",
			_inputs_text(),
			errors.size(),
		]
	)
	if problems.is_empty():
		print(VERDICT + "PASS (%s)" % summary)
	else:
		print(VERDICT + "FAIL (%s; %s)" % ["; ".join(problems), summary])
	_stage.quit(0 if problems.is_empty() else 1)


static func _inputs_text() -> String:
	var inputs := OS.get_connected_midi_inputs()
	return ", ".join(inputs) if not inputs.is_empty() else "none connected"
