extends Node
## The demo's --self-test: plays the music for a while, then checks that the pianist moved, that the
## modifier had nothing to warn about (skeleton, source, model) and that no error was printed, and
## quits with 0 (pass) or 1 (fail) after one verdict line:
##     cadenza self-test: PASS (5.0 s of traumerei.wav: 14 of 14 joints moved, head 4.1°, ...)
##     cadenza self-test: FAIL (0 of 14 joints moved more than 0.5° (at least 10 must); ...)

const VERDICT := "cadenza self-test: "
# A joint counts as moved when it turned this far from the seated pose; breathing alone turns the
# chest about 2°, music a good deal more.
const MOVED_DEGREES := 0.5
# How many of the 14 canonical joints must have moved: most of the body, not breathing alone.
const MOVED_JOINTS := 10
const ErrorLog := preload("error_log.gd")

var _log := ErrorLog.new()
var _watching := false
var _stage: Node3D
var _seated := {}  # canonical joint -> its seated pose rotation
var _largest := {}  # canonical joint -> largest turn from it, radians
var _beats := 0
var _onsets := 0


func _init() -> void:
	# As the project's autoload it starts before the main scene loads, so errors loading the scene
	# are caught too.
	for arg in OS.get_cmdline_user_args():
		if arg.begins_with("--self-test"):
			_watch_errors()


## Starts watching `stage`, whose pianist is seated already; the verdict comes after `seconds`.
func run(stage: Node3D, seconds: float) -> void:
	_watch_errors()
	_stage = stage
	var skeleton: Skeleton3D = stage.skeleton
	for joint in CadenzaHumanoid.joint_names():
		_seated[joint] = skeleton.get_bone_pose_rotation(skeleton.find_bone(joint))
		_largest[joint] = 0.0
	stage.modifier.beat.connect(func(_index, _strength): _beats += 1)
	stage.modifier.onset.connect(func(_strength): _onsets += 1)
	# Read while the gestures are applied: the skeleton puts its own pose back after each frame.
	stage.modifier.modification_processed.connect(_measure)
	get_tree().create_timer(seconds).timeout.connect(_finish.bind(seconds))


func _watch_errors() -> void:
	if not _watching:
		OS.add_logger(_log)
		_watching = true


func _measure() -> void:
	var skeleton: Skeleton3D = _stage.skeleton
	for joint in _seated:
		var now := skeleton.get_bone_pose_rotation(skeleton.find_bone(joint))
		_largest[joint] = maxf(_largest[joint], (_seated[joint].inverse() * now).get_angle())


func _finish(seconds: float) -> void:
	var music: AudioStreamPlayer = _stage.music
	var heard := music.get_playback_position() if music.playing else 0.0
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
	for warning in _stage.modifier._get_configuration_warnings():
		problems.append("modifier warning: " + warning)
	var errors := _log.take()
	for error in errors:
		problems.append(error.report)
	var music_name: String = music.stream.resource_path.get_file() if music.stream else "nothing"
	var summary := (
		"%.1f s of %s: %d of %d joints moved, head %.1f°, %d beats, %d onsets, %d errors"
		% [
			seconds,
			music_name if music_name != "" else "generated music",
			moved,
			_largest.size(),
			rad_to_deg(_largest["Head"]),
			_beats,
			_onsets,
			errors.size(),
		]
	)
	if problems.is_empty():
		print(VERDICT + "PASS (%s)" % summary)
	else:
		print(VERDICT + "FAIL (%s; %s)" % ["; ".join(problems), summary])
	_stage.quit(0 if problems.is_empty() else 1)
