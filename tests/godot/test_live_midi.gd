extends "modifier_test_case.gd"
## Live MIDI timed right: notes sent through Input as an instrument's, at a played tempo, give beats
## at that tempo, the tempo in get_features() and motion; a note moves the bones in the frame it
## arrives; and a MIDI file played live through MidiFilePlayer gives the features the core's offline
## analysis gives the same notes. The modifier is advanced by hand (Skeleton3D.advance, applied at
## the end of the frame) by 1 / 60 s a frame, so game time is exact whatever the machine's load.

const FPS := 60.0
const FILE := "user://test_live_midi.mid"
## The head of a MIDI file's bake and of the file played live: at most this far apart on average,
## and 4 x this at worst (live notes come up to a display frame early: at a nod's steepest, 2-3 deg).
const LIVE_BAKE_DEGREES := 1.0


func after_each() -> void:
	if FileAccess.file_exists(FILE):
		DirAccess.remove_absolute(FILE)


func _manual(modifier: MusicGestureModifier3D) -> Skeleton3D:
	var skeleton := modifier.get_parent() as Skeleton3D
	skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	modifier.midi_input = true
	return skeleton


## One frame: the skeleton's modifiers advance by 1 / FPS at its end.
func _frame(skeleton: Skeleton3D) -> void:
	skeleton.advance(1.0 / FPS)
	await get_tree().process_frame


## Without `flush`, the event waits in Godot's buffer as a MIDI driver's thread leaves it.
func _send(message: MIDIMessage, pitch: int, velocity: int, flush := true) -> void:
	MidiFilePlayer.send_note(message, pitch, velocity)
	if flush:
		Input.flush_buffered_events()


## Every joint's pose rotation, read while the modification shows.
func _rotations(skeleton: Skeleton3D) -> Array[Quaternion]:
	var rotations: Array[Quaternion] = []
	for bone in skeleton.get_bone_count():
		rotations.append(skeleton.get_bone_pose_rotation(bone))
	return rotations


## Plays `bpm` quarter notes (every fourth accented) for `seconds`, a frame every 1 / FPS s: the
## notes played since the last frame are sent first, then the frame is processed. Returns the
## game times of the beats signalled and the Head's angle on every frame.
func _play_at(modifier: MusicGestureModifier3D, bpm: float, seconds: float) -> Dictionary:
	var skeleton := _manual(modifier)
	var heard := {"beats": [], "turns": [], "played": []}
	var clock := [0.0]
	modifier.beat.connect(func(_index, _strength): heard.beats.append(clock[0]))
	var head := skeleton.find_bone("Head")
	skeleton.skeleton_updated.connect(
		func(): heard.turns.append(skeleton.get_bone_pose_rotation(head).get_angle())
	)
	var period := 60.0 / bpm
	var next_note := 0.5
	var count := 0
	for frame in int(seconds * FPS):
		clock[0] = (frame + 1) / FPS
		while bpm > 0.0 and next_note < clock[0]:
			if count > 0:
				_send(MIDI_MESSAGE_NOTE_OFF, 60 + (count - 1) % 5, 0)
			_send(MIDI_MESSAGE_NOTE_ON, 60 + count % 5, 120 if count % 4 == 0 else 80)
			heard.played.append(next_note)
			count += 1
			next_note += period
		await _frame(skeleton)
	return heard


func test_notes_played_live_give_beats_at_their_tempo_and_move_the_head() -> void:
	var resting := await _play_at(_rigged(), 0.0, 6.0)
	for bpm: float in [90.0, 150.0]:
		var modifier := _rigged()
		var heard := await _play_at(modifier, bpm, 12.0)
		var period := 60.0 / bpm
		var tempo: float = modifier.get_features()["tempo"]
		assert_true(absf(tempo / bpm - 1.0) < 0.03, "tempo %.1f for %.0f BPM played" % [tempo, bpm])
		var late: Array = heard.beats.filter(func(t): return t > 6.0)
		assert_true(
			late.size() >= int(5.0 / period), "%d beats in 6 s at %d BPM" % [late.size(), bpm]
		)
		for k in range(1, late.size()):
			var interval: float = late[k] - late[k - 1]
			assert_true(
				absf(interval - period) < 0.04, "beat interval %.3f s at %d BPM" % [interval, bpm]
			)
		var worst := 0.0
		for beat: float in late:
			var nearest := INF
			for played: float in heard.played:
				nearest = minf(nearest, absf(beat - played))
			worst = maxf(worst, nearest)
		assert_true(worst < 0.04, "a beat %.0f ms from the nearest played note" % (worst * 1000.0))
		var motion: float = heard.turns.max() - heard.turns.min()
		var rest: float = resting.turns.max() - resting.turns.min()
		assert_true(
			motion > maxf(2.0 * rest, deg_to_rad(2.0)),
			"head %.2f deg playing, %.2f at rest" % [rad_to_deg(motion), rad_to_deg(rest)]
		)
		print(
			(
				(
					"live MIDI at %d BPM in Godot: tempo %.2f, %d beats after 6 s, worst %.1f ms"
					+ " from a note; head range %.2f deg (%.2f at rest)"
				)
				% [bpm, tempo, late.size(), worst * 1000.0, rad_to_deg(motion), rad_to_deg(rest)]
			)
		)


func test_equal_notes_keep_an_equal_loudness() -> void:
	var modifier := _rigged()
	var skeleton := _manual(modifier)
	var loudness: Array[float] = []
	for frame in int(8.0 * FPS):
		if frame % 30 == 0:  # 120 BPM
			_send(MIDI_MESSAGE_NOTE_ON, 64, 100)
		if frame % 30 == 3:
			loudness.append(modifier.get_features()["loudness"])
		if frame % 30 == 15:
			_send(MIDI_MESSAGE_NOTE_OFF, 64, 0)
		await _frame(skeleton)
	assert_true(loudness.max() - loudness.min() < 0.5, "loudness %s dB" % [loudness])
	assert_almost_eq(modifier.get_features()["note_density"], 2.0, 0.3)


## Two runs of one character from the same start: one with a note before frame 30. The first frame
## whose bones differ is when the note moved them.
func test_a_note_moves_the_bones_in_the_frame_it_arrives() -> void:
	var runs := []
	var arrival_usec := 0
	var moved_usec := [0]
	for with_note in [false, true]:
		var modifier := _rigged()
		var skeleton := _manual(modifier)
		var frames: Array = []
		skeleton.skeleton_updated.connect(
			func():
				frames.append(_rotations(skeleton))
				if frames.size() == 31:
					moved_usec[0] = Time.get_ticks_usec()
		)
		for frame in 60:
			if with_note and frame == 30:
				arrival_usec = Time.get_ticks_usec()
				_send(MIDI_MESSAGE_NOTE_ON, 67, 110)
			await _frame(skeleton)
		runs.append(frames)
		skeleton.free()
	var first_moved := -1
	for frame in mini(runs[0].size(), runs[1].size()):
		for bone in runs[0][frame].size():
			# Compared by components: angle_to's float acos reads turns under about 5e-4 rad as 0.
			var difference: Quaternion = runs[0][frame][bone] - runs[1][frame][bone]
			if first_moved < 0 and difference.length() > 1e-6:
				first_moved = frame
	print(
		(
			(
				"live MIDI latency: a note sent before frame 30 first moved the bones on frame %d"
				+ " (%.1f ms of game time later), %d us of real time from parse_input_event to"
				+ " the modified pose"
			)
			% [first_moved, (first_moved - 30) * 1000.0 / FPS, moved_usec[0] - arrival_usec]
		)
	)
	assert_eq(first_moved, 30, "moved on the frame the note arrived in")


## Game time (the sum of the process deltas, as the modifier's clock) when MIDI reaches _input.
class Arrivals:
	extends Node
	var clock := 0.0
	var longest_step := 0.0
	var arrived: Array[float] = []

	func _process(delta: float) -> void:
		clock += delta
		longest_step = maxf(longest_step, delta)

	func _input(event: InputEvent) -> void:
		if event is InputEventMIDI:
			arrived.append(clock)


## Godot hands the MIDI that came in during a frame to _input at the start of the next; the note is
## applied on the modifier's next feature frame (100 a second). Up to 100 frames a second that is
## the next processed frame; above it (headless runs unthrottled), within 10 ms of game time.
func test_without_flushing_a_note_moves_the_bones_within_the_next_feature_frame() -> void:
	var modifier := _rigged()
	modifier.midi_input = true
	var arrivals: Arrivals = add_child_autofree(Arrivals.new())
	var onsets: Array[float] = []
	modifier.onset.connect(func(_strength): onsets.append(arrivals.clock))
	await get_tree().process_frame
	await get_tree().process_frame
	_send(MIDI_MESSAGE_NOTE_ON, 60, 100, false)  # as a MIDI driver's thread does: buffered by Godot
	for frame in 8:
		await get_tree().process_frame
	assert_eq(onsets.size(), 1, "one onset")
	assert_eq(arrivals.arrived.size(), 1, "one arrival")
	var elapsed: float = onsets[0] - arrivals.arrived[0]
	print(
		(
			(
				"live MIDI without flushing: the bones moved %.1f ms of game time after the note reached"
				+ " _input, at %.0f frames a second"
			)
			% [elapsed * 1000.0, 1.0 / arrivals.longest_step]
		)
	)
	assert_true(
		elapsed <= 0.01 + arrivals.longest_step + 1e-6,
		"%.1f ms: in the step that reaches the next feature frame" % (elapsed * 1000.0)
	)


## A MIDI file: rubato quarter notes with dynamics, a chord every fourth beat, the pedal.
func _write_file() -> void:
	var ticks := 480
	var track := PackedByteArray()
	var beat_seconds := 0.0
	var last_tick := 0
	var events := []  # [tick, bytes]
	for i in 40:
		var bpm := 100.0 * (1.0 + 0.1 * sin(i * 0.5))
		var tick := int(beat_seconds * 2.0 * ticks)  # 120 BPM file tempo: 960 ticks a second
		var note := 60 + (i * 5) % 12
		var velocity := 50 + (i * 37) % 70
		events.append([tick, [0x90, note, velocity]])
		events.append([tick + 200, [0x80, note, 0]])
		if i % 4 == 0:
			events.append([tick + 5, [0x90, 48, velocity]])
			events.append([tick + 5, [0xB0, 64, 127]])
			events.append([tick + 1500, [0xB0, 64, 0]])
			events.append([tick + 1500, [0x80, 48, 0]])
		beat_seconds += 60.0 / bpm
	events.sort_custom(func(a, b): return a[0] < b[0])
	for event in events:
		track.append_array(_variable_length(event[0] - last_tick))
		track.append_array(PackedByteArray(event[1]))
		last_tick = event[0]
	track.append_array(PackedByteArray([0, 0xFF, 0x2F, 0]))
	var file := FileAccess.open(FILE, FileAccess.WRITE)
	file.store_buffer("MThd".to_ascii_buffer())
	file.store_buffer(PackedByteArray([0, 0, 0, 6, 0, 0, 0, 1, ticks >> 8, ticks & 255]))
	file.store_buffer("MTrk".to_ascii_buffer())
	file.store_buffer(
		PackedByteArray(
			[
				track.size() >> 24,
				(track.size() >> 16) & 255,
				(track.size() >> 8) & 255,
				track.size() & 255
			]
		)
	)
	file.store_buffer(track)
	file.close()


func _variable_length(value: int) -> PackedByteArray:
	var bytes := PackedByteArray([value & 0x7F])
	value >>= 7
	while value > 0:
		bytes.insert(0, 0x80 | (value & 0x7F))
		value >>= 7
	return bytes


## The modifier's latest feature frame after display frame n: floor((n + 1) * 100 / 60).
func _latest_feature_frame(display_frame: int) -> int:
	return int(floor((display_frame + 1) * 100.0 / FPS + 1e-6))


func test_a_file_played_live_gives_the_features_of_its_offline_analysis() -> void:
	_write_file()
	var modifier := _rigged()
	var skeleton := _manual(modifier)
	var player: MidiFilePlayer = add_child_autofree(MidiFilePlayer.new())
	player.process_mode = Node.PROCESS_MODE_DISABLED  # advanced by hand, with the skeleton
	player.path = FILE
	assert_true(player.sequence.get_event_count() > 100, "events read")
	var offline: Array = player.sequence.analyze(100)
	var live: Array = []
	var live_beats: Array[int] = []  # the latest feature frame when each beat was signalled
	modifier.beat.connect(
		func(_index, _strength): live_beats.append(_latest_feature_frame(live.size()))
	)
	player.play()
	for frame in int((player.sequence.get_duration() + 0.5) * FPS):
		player.advance(1.0 / FPS)
		await _frame(skeleton)
		live.append(modifier.get_features())
	assert_false(player.playing, "finished")
	# Live notes arrive up to a display frame and a feature frame early (27 ms): each live value is
	# compared with the nearest offline value within 3 feature frames of it.
	var worst := {"pitch": 0.0, "loudness": 0.0, "note_density": 0.0, "tempo": 0.0}
	var tempo_error_sum := 0.0
	for n in live.size():
		var k := _latest_feature_frame(n)
		if k + 3 >= offline.size():
			break  # the offline frames end at the file's end
		for name: String in worst:
			var best := INF
			for shift in range(-3, 4):
				var other: float = offline[clampi(k + shift, 0, offline.size() - 1)][name]
				var difference: float = absf(live[n][name] - other)
				if name == "tempo":
					difference /= maxf(other, 1.0)
				best = minf(best, difference)
			worst[name] = maxf(worst[name], best)
			if name == "tempo":
				tempo_error_sum += best
	var offline_beats: Array[int] = []
	for k in offline.size():
		if offline[k]["beat"] > 0.5:
			offline_beats.append(k)
	live_beats = live_beats.filter(func(k): return k < offline.size())  # not the tail past the end
	var worst_beat := 0
	for k in offline_beats:
		var nearest := 1 << 30
		for other in live_beats:
			nearest = mini(nearest, absi(other - k))
		worst_beat = maxi(worst_beat, nearest)
	print(
		(
			(
				"live MIDI file vs offline analysis (within 3 feature frames): worst pitch %.1f,"
				+ " loudness %.2f dB, density %.2f/s, tempo %.1f %% (mean %.2f %%); beats %d live,"
				+ " %d offline, worst %d feature frames apart"
			)
			% [
				worst.pitch,
				worst.loudness,
				worst.note_density,
				worst.tempo * 100.0,
				tempo_error_sum / live.size() * 100.0,
				live_beats.size(),
				offline_beats.size(),
				worst_beat
			]
		)
	)
	assert_eq(worst.pitch, 0.0, "the melody")
	assert_true(worst.loudness < 1.0, "loudness within 1 dB: %s" % [worst])
	assert_true(worst.note_density < 0.6, "density within one onset in 2 s: %s" % [worst])
	assert_true(worst.tempo < 0.05, "tempo within 5 %%: %s" % [worst])
	assert_true(tempo_error_sum / live.size() < 0.01, "tempo within 1 % on average")
	assert_true(absi(live_beats.size() - offline_beats.size()) <= 1, "as many beats")
	# A beat is signalled on the display frame that steps its feature frame: up to 2 frames later.
	assert_true(worst_beat <= 5, "each beat within 50 ms of the offline one")


## The node's bake of a MIDI file is the motion the file gives played live: the head's rotation on
## every frame against the bake's key at the frame's time, within LIVE_BAKE_DEGREES, while the head
## nods several times that (measured: 0.46 deg on average, 2.37 at worst, a 7.5 deg nod).
func test_a_midi_file_bakes_the_motion_it_gives_played_live() -> void:
	_write_file()
	var sequence := MidiSequence.new()
	assert_eq(sequence.load(FILE), OK)
	var animation: Animation = _rigged().bake_animation(sequence, int(FPS))
	assert_not_null(animation)
	assert_almost_eq(animation.length, sequence.get_duration(), 1e-3)
	var keys := int(floor(sequence.get_duration() * FPS)) + 1
	var head_track := -1
	for t in animation.get_track_count():
		assert_eq(animation.track_get_key_count(t), keys)
		if str(animation.track_get_path(t)).ends_with(":Head"):
			head_track = t
	assert_true(head_track >= 0, "a Head track")

	var modifier := _rigged()
	var skeleton := _manual(modifier)
	var head := skeleton.find_bone("Head")
	var live: Array[Quaternion] = []
	skeleton.skeleton_updated.connect(func(): live.append(skeleton.get_bone_pose_rotation(head)))
	var player: MidiFilePlayer = add_child_autofree(MidiFilePlayer.new())
	player.process_mode = Node.PROCESS_MODE_DISABLED
	player.path = FILE
	player.play()
	for frame in keys - 1:
		player.advance(1.0 / FPS)
		await _frame(skeleton)
	assert_eq(live.size(), keys - 1, "a pose a frame")
	var worst := 0.0
	var total := 0.0
	var lowest := INF
	var highest := -INF
	for n in live.size():  # live frame n is at (n + 1) / FPS s: key n + 1
		var baked: Quaternion = animation.track_get_key_value(head_track, n + 1)
		var apart := rad_to_deg(baked.angle_to(live[n]))
		worst = maxf(worst, apart)
		total += apart
		lowest = minf(lowest, baked.get_euler().x)
		highest = maxf(highest, baked.get_euler().x)
	var nod := rad_to_deg(highest - lowest)
	print(
		(
			"MIDI file baked vs played live: head %.2f deg apart at worst, %.2f on average, nodding %.1f deg"
			% [worst, total / live.size(), nod]
		)
	)
	var message := "%.2f deg apart, %.2f on average, nod %.1f" % [worst, total / live.size(), nod]
	assert_true(total / live.size() < LIVE_BAKE_DEGREES, message)
	assert_true(worst < 4.0 * LIVE_BAKE_DEGREES, message)
	assert_true(nod > 4.0 * LIVE_BAKE_DEGREES, "the head nods %.1f deg" % nod)
	expect_engine_error("the MIDI sequence is empty")
	assert_null(modifier.bake_animation(MidiSequence.new(), 30))


func test_a_bad_file_gives_an_error_and_an_empty_sequence() -> void:
	var file := FileAccess.open(FILE, FileAccess.WRITE)
	file.store_buffer("MThd not really".to_ascii_buffer())
	file.close()
	var sequence := MidiSequence.new()
	expect_engine_error("is not a readable MIDI file")
	assert_eq(sequence.load(FILE), ERR_PARSE_ERROR)
	assert_eq(sequence.get_event_count(), 0)
	assert_eq(sequence.analyze().size(), 0)
	expect_engine_error("no file")
	assert_eq(sequence.load("user://no_such.mid"), ERR_FILE_NOT_FOUND)
	expect_engine_error("outside")
	assert_null(sequence.get_event(0))


func test_notes_played_while_a_recording_plays_are_timed_right_when_midi_takes_over() -> void:
	var modifier := _rigged()
	modifier.midi_input = true
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	modifier.get_parent().add_child(player)
	modifier.source = modifier.get_path_to(player)
	player.play()
	var start := Time.get_ticks_msec()
	var played := 0
	while Time.get_ticks_msec() - start < 4000:
		if Time.get_ticks_msec() - start >= 500 + played * 600:  # 100 BPM, over the clicks' 120
			_send(MIDI_MESSAGE_NOTE_ON, 60 + played % 3, 90)
			played += 1
		await get_tree().process_frame
	player.stop()  # MIDI drives the gestures from here: it has heard every note at its time
	await get_tree().process_frame
	await get_tree().process_frame
	var tempo: float = modifier.get_features()["tempo"]
	assert_true(absf(tempo - 100.0) < 3.0, "tempo %.1f from %d notes" % [tempo, played])
