extends "../godot_runner/test_case.gd"
## MidiRenderer: a MIDI file played with FluidSynth into an AudioStreamWAV, for the demo's "open
## your own MIDI file". Small files are written here; the bundled piece is the demo's own.

const TICKS_PER_QUARTER := 96
const SECONDS_PER_QUARTER := 0.5  # a file without tempo events plays at 120 BPM
const RELEASE_SECONDS := 2.0  # rendered after the last event
const WINDOW_SECONDS := 0.005
const SCRATCH := "user://cadenza_midi_renderer_test.mid"


func after_each() -> void:
	DirAccess.remove_absolute(ProjectSettings.globalize_path(SCRATCH))


## A format-0 file: each note is [start quarter, quarters, pitch].
func _write_midi(notes: Array) -> String:
	var events := []
	for note in notes:
		events.append([int(note[0] * TICKS_PER_QUARTER), 1, [0x90, note[2], 96]])
		events.append([int((note[0] + note[1]) * TICKS_PER_QUARTER), 0, [0x80, note[2], 0]])
	events.sort_custom(func(a, b): return a[0] < b[0] or (a[0] == b[0] and a[1] < b[1]))
	var track := PackedByteArray()
	var previous := 0
	for event in events:
		track.append_array(_variable_length(event[0] - previous))
		track.append_array(PackedByteArray(event[2]))
		previous = event[0]
	track.append_array(PackedByteArray([0, 0xFF, 0x2F, 0]))
	var file := FileAccess.open(SCRATCH, FileAccess.WRITE)
	file.big_endian = true
	file.store_buffer("MThd".to_ascii_buffer())
	file.store_32(6)
	file.store_16(0)
	file.store_16(1)
	file.store_16(TICKS_PER_QUARTER)
	file.store_buffer("MTrk".to_ascii_buffer())
	file.store_32(track.size())
	file.store_buffer(track)
	file.close()
	return SCRATCH


func _variable_length(value: int) -> PackedByteArray:
	var out := PackedByteArray([value & 0x7F])
	value >>= 7
	while value > 0:
		out.insert(0, 0x80 | (value & 0x7F))
		value >>= 7
	return out


## Root mean square of the 16-bit samples in consecutive windows.
func _envelope(stream: AudioStreamWAV) -> PackedFloat32Array:
	var data := stream.data
	var per_window := int(WINDOW_SECONDS * stream.mix_rate)
	var out := PackedFloat32Array()
	for start in range(0, data.size() / 2 - per_window, per_window):
		var sum := 0.0
		for i in per_window:
			var sample := data.decode_s16((start + i) * 2) / 32768.0
			sum += sample * sample
		out.append(sqrt(sum / per_window))
	return out


## Times where the envelope jumps: a window four times louder than the 40 ms before it (silence
## before the start).
func _onsets(envelope: PackedFloat32Array) -> Array:
	var found := []
	var history := int(0.04 / WINDOW_SECONDS)
	for i in envelope.size():
		var before := 0.0
		for j in range(maxi(0, i - history), i):
			before += envelope[j]
		before /= history
		var time := i * WINDOW_SECONDS
		if envelope[i] > 0.01 and envelope[i] > 4.0 * before:
			if found.is_empty() or time - found[-1] > 0.1:
				found.append(time)
	return found


func test_a_small_file_renders_with_its_notes_where_they_start() -> void:
	var notes := [[0.0, 0.5, 60], [2.0, 0.5, 64], [3.0, 0.5, 67]]
	var stream: AudioStreamWAV = MidiRenderer.render_file(_write_midi(notes))
	assert_not_null(stream)
	if stream == null:
		return
	assert_eq(stream.format, AudioStreamWAV.FORMAT_16_BITS)
	assert_eq(stream.mix_rate, 44100)
	assert_false(stream.stereo)
	var music := 3.5 * SECONDS_PER_QUARTER
	assert_almost_eq(
		stream.get_length(), music + RELEASE_SECONDS, 0.01, "the notes and their release"
	)
	var envelope := _envelope(stream)
	var loudest := 0.0
	for value in envelope:
		loudest = maxf(loudest, value)
	assert_true(loudest > 0.1, "not silent: the peak is scaled to -3 dBFS")
	var heard := _onsets(envelope)
	assert_eq(heard.size(), notes.size(), "one onset per note: %s" % [heard])
	for i in mini(heard.size(), notes.size()):
		assert_almost_eq(heard[i], notes[i][0] * SECONDS_PER_QUARTER, 0.02, "note %d" % i)
	var tail_start := int((music + 1.5) / WINDOW_SECONDS)
	assert_true(envelope[tail_start] < loudest / 100.0, "quiet long after the last note")


func test_the_bundled_piece_renders_as_long_as_the_builds_audio() -> void:
	var rendered: AudioStreamWAV = MidiRenderer.render_file("res://demo/music/traumerei.mid")
	var built: AudioStream = load("res://demo/music/traumerei.wav")
	assert_not_null(rendered)
	assert_not_null(built, "tools/cadenza build renders it and the import brings it in")
	if rendered and built:
		assert_true(rendered.get_length() > 60.0)
		assert_almost_eq(rendered.get_length(), built.get_length(), 0.01)


func test_a_corrupt_file_gives_null_and_says_why() -> void:
	var file := FileAccess.open(SCRATCH, FileAccess.WRITE)
	file.store_buffer("MThd".to_ascii_buffer() + PackedByteArray([0, 0, 0, 6, 0, 1]))
	file.close()
	expect_engine_error("is not a readable MIDI file: byte")
	assert_null(MidiRenderer.render_file(SCRATCH))


func test_a_missing_file_or_soundfont_gives_null_and_says_why() -> void:
	expect_engine_error("MidiRenderer: no file 'user://cadenza_no_such.mid'")
	assert_null(MidiRenderer.render_file("user://cadenza_no_such.mid"))
	expect_engine_error("soundfont not found: /nonexistent/font.sf2")
	assert_null(MidiRenderer.render_file(_write_midi([[0.0, 1.0, 60]]), "/nonexistent/font.sf2"))
