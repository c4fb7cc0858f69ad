extends SceneTree
## The soak's Godot side (tools/soak.py runs it and watches the process):
##   godot --headless --path godot_project -s ../tools/soak.gd -- --seconds N --seed S --period P
## Characters on every kind of source at once: a stream player, a live bus (its capture), live MIDI
## sent through Input.parse_input_event. Every `period` seconds one random change (seeded) of those
## a game or an editor makes, every kind once in each round of eight. Then everything is put back as
## it started, and the run ends.
## Protocol lines on stdout, each "@@soak WHAT ...":
##   baseline             set up and settled: threads and files now are the baseline
##   change KIND DETAIL   one change made
##   restored             as at the baseline again, settled
##   beats K=N ...        beats signalled per source kind over the run, then over the settled end
##   done                 about to quit

const ClickTrack := preload("../tests/godot/click_track.gd")
const MARK := "@@soak "
const BUS := "SoakBus"
const MODEL := "res://addons/cadenza/models/default.onnx"
const PRESETS := ["still", "normal", "exaggerated", "rhythmic"]
const KINDS := ["stream", "bus", "midi"]
const PER_KIND := 2
const SETTLE_SECONDS := 8.0
const MIDI_BPM := 120.0
const CHANGES := ["seek", "stream", "pause", "model", "profile", "character", "bus", "midi_input"]

# Named for the process, so that soaks side by side do not share it.
var _corrupt_model := "user://soak_corrupt_model_%d.onnx" % OS.get_process_id()
var _rng := RandomNumberGenerator.new()  # the changes: the same for a seed on any machine
var _notes := RandomNumberGenerator.new()  # the live notes, which follow the frames
var _streams: Array[AudioStreamWAV] = []
var _stream_player: AudioStreamPlayer
var _bus_player: AudioStreamPlayer
var _characters := {}  # kind -> Array of Skeleton3D
var _beats := {}  # kind -> beats signalled
var _changes := {}  # kind of change -> how many
var _midi_clock := 0.0
var _midi_note := -1
var _model_changes := 0
var _next_changes: Array = []  # every kind of change once, in a random order, then again


func _initialize() -> void:
	var args := _arguments()
	_rng.seed = int(args.get("seed", "1"))
	var seconds := float(args.get("seconds", "60"))
	var period := float(args.get("period", "3"))
	for kind in KINDS:
		_beats[kind] = 0
	for change in CHANGES:
		_changes[change] = 0
	_write_corrupt_model()
	_run(seconds, period)


func _arguments() -> Dictionary:
	var args := {}
	var user_args := OS.get_cmdline_user_args()
	for i in range(0, user_args.size() - 1, 2):
		args[user_args[i].trim_prefix("--")] = user_args[i + 1]
	return args


## The shipped model cut in half: what a model file broken on disk looks like.
func _write_corrupt_model() -> void:
	var bytes := FileAccess.get_file_as_bytes(MODEL)
	var file := FileAccess.open(_corrupt_model, FileAccess.WRITE)
	file.store_buffer(bytes.slice(0, bytes.size() / 2))
	file.close()


func _say(line: String) -> void:
	print(MARK + line)


func _run(seconds: float, period: float) -> void:
	await process_frame
	_streams = [_looping(ClickTrack.make(100.0, 12.0, 3)), _looping(ClickTrack.make(135.0, 9.0, 5))]
	_make_bus()
	_stream_player = _player(_streams[0], "Master")
	_bus_player = _player(_streams[1], BUS)
	_set_up_characters()
	await _wait(SETTLE_SECONDS)
	_say("baseline")
	var until := Time.get_ticks_msec() + int(seconds * 1000.0)
	while Time.get_ticks_msec() < until:
		await _wait(period)
		_change()
	_restore()
	var run_beats := _beats.duplicate()
	for kind in KINDS:
		_beats[kind] = 0
	await _wait(SETTLE_SECONDS)
	_say("restored")
	await _wait(3.0)  # tools/soak.py samples the process meanwhile
	_say("beats " + _counts(run_beats))
	_say("beats_after_restore " + _counts(_beats))
	_say("changes " + _counts(_changes))
	for kind in KINDS:
		for skeleton in _characters[kind]:
			skeleton.free()
	_stream_player.stop()
	_bus_player.stop()
	# The audio server lets a stopped playback go on its next mix: quitting before it would leak it.
	await create_timer(0.5).timeout
	_stream_player.free()
	_bus_player.free()
	DirAccess.remove_absolute(_corrupt_model)
	_streams.clear()  # what this script holds would be reported leaked at exit
	_characters.clear()
	await process_frame
	_say("done")
	quit(0)


func _counts(counts: Dictionary) -> String:
	var parts := PackedStringArray()
	for key in counts:
		parts.append("%s=%d" % [key, counts[key]])
	return " ".join(parts)


## Waits `seconds` while sending live MIDI notes, a steady MIDI_BPM, every frame.
func _wait(seconds: float) -> void:
	var until := Time.get_ticks_msec() + int(seconds * 1000.0)
	while Time.get_ticks_msec() < until:
		var delta := await _frame()
		_midi_clock += delta
		if _midi_clock >= 60.0 / MIDI_BPM:
			_midi_clock -= 60.0 / MIDI_BPM
			if _midi_note >= 0:
				MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_OFF, _midi_note)
			_midi_note = 48 + _notes.randi_range(0, 24)
			MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, _midi_note, _notes.randi_range(60, 110))


func _frame() -> float:
	var before := Time.get_ticks_usec()
	await process_frame
	return (Time.get_ticks_usec() - before) / 1e6


func _looping(wav: AudioStreamWAV) -> AudioStreamWAV:
	wav.loop_mode = AudioStreamWAV.LOOP_FORWARD
	wav.loop_end = wav.data.size() / 2
	return wav


func _make_bus() -> void:
	AudioServer.add_bus()
	AudioServer.set_bus_name(AudioServer.bus_count - 1, BUS)


func _player(stream: AudioStream, bus: String) -> AudioStreamPlayer:
	var player := AudioStreamPlayer.new()
	player.stream = stream
	player.bus = bus
	root.add_child(player)
	player.play()
	return player


func _set_up_characters() -> void:
	for kind in KINDS:
		_characters[kind] = []
		for i in PER_KIND:
			_add_character(kind, MODEL if i == 0 else "", PRESETS[1])


func _add_character(kind: String, model: String, preset: String) -> void:
	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, 1.75)
	var modifier := MusicGestureModifier3D.new()
	modifier.set("model", model)
	modifier.profile = load("res://addons/cadenza/presets/%s.tres" % preset)
	skeleton.add_child(modifier)
	root.add_child(skeleton)
	match kind:
		"stream":
			modifier.source = modifier.get_path_to(_stream_player)
		"bus":
			modifier.bus = BUS
		"midi":
			modifier.midi_input = true
	modifier.beat.connect(func(_index, _strength): _beats[kind] += 1)
	_characters[kind].append(skeleton)


func _modifier(skeleton: Skeleton3D) -> MusicGestureModifier3D:
	return skeleton.get_child(0)


func _any_character() -> Skeleton3D:
	var kind: String = KINDS[_rng.randi_range(0, KINDS.size() - 1)]
	return _characters[kind][_rng.randi_range(0, PER_KIND - 1)]


func _change() -> void:
	if _next_changes.is_empty():
		_next_changes = CHANGES.duplicate()
		for i in range(_next_changes.size() - 1, 0, -1):  # Fisher-Yates, on the seeded generator
			var j := _rng.randi_range(0, i)
			var swap = _next_changes[i]
			_next_changes[i] = _next_changes[j]
			_next_changes[j] = swap
	var change: String = _next_changes.pop_back()
	_changes[change] += 1
	var detail := ""
	match change:
		"seek":
			var to := _rng.randf() * _stream_player.stream.get_length()
			_stream_player.seek(to)
			detail = "%.2f s" % to
		"stream":
			var next := _streams[1] if _stream_player.stream == _streams[0] else _streams[0]
			_stream_player.stream = next
			_stream_player.play()
			detail = "%.0f s long" % next.get_length()
		"pause":
			_stream_player.stream_paused = not _stream_player.stream_paused
			detail = "paused" if _stream_player.stream_paused else "resumed"
		"model":  # in turn, so that every run that swaps a model meets the corrupt one first
			var model: String = [_corrupt_model, MODEL, ""][_model_changes % 3]
			_model_changes += 1
			_modifier(_any_character()).set("model", model)  # a path, read now: the corrupt one fails
			detail = model if model else "none"
		"profile":
			var preset: String = PRESETS[_rng.randi_range(0, PRESETS.size() - 1)]
			_modifier(_any_character()).profile = load(
				"res://addons/cadenza/presets/%s.tres" % preset
			)
			detail = preset
		"character":
			var kind: String = KINDS[_rng.randi_range(0, KINDS.size() - 1)]
			var index := _rng.randi_range(0, PER_KIND - 1)
			_characters[kind][index].free()
			_characters[kind].remove_at(index)
			_add_character(
				kind, MODEL if _rng.randf() < 0.5 else "", PRESETS[_rng.randi_range(0, 3)]
			)
			detail = kind
		"bus":
			AudioServer.remove_bus(AudioServer.get_bus_index(BUS))
			_make_bus()
			detail = "removed and made again"
		"midi_input":
			var modifier := _modifier(_characters["midi"][_rng.randi_range(0, PER_KIND - 1)])
			modifier.midi_input = not modifier.midi_input
			detail = "on" if modifier.midi_input else "off"
	_say("change %s %s" % [change, detail])


## Back to the set-up the baseline was taken in: the first stream playing, the characters made anew.
func _restore() -> void:
	for kind in KINDS:
		for skeleton in _characters[kind]:
			skeleton.free()
	_stream_player.stream = _streams[0]
	_stream_player.stream_paused = false
	_stream_player.play()
	_set_up_characters()
