extends "../godot_runner/test_case.gd"
## The demo's MIDI input list (res://demo/midi_inputs.gd), driven with the names it is given: it
## shows every connected input, marks the one a note came from, says plainly when none is
## connected, follows instruments plugged in and out, and leaves the demo's own notes unmarked.

const MidiInputs := preload("res://demo/midi_inputs.gd")
const SEABOARD := "Seaboard RISE 49"
const LINNSTRUMENT := "LinnStrument MIDI 1"

var _connected := PackedStringArray()
var _panel: VBoxContainer


func before_each() -> void:
	_connected = PackedStringArray([SEABOARD, LINNSTRUMENT])
	_panel = MidiInputs.new()
	_panel.list_inputs = func() -> PackedStringArray: return _connected
	add_child_autofree(_panel)


func _note_from(device: int) -> void:
	MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, 60, 90, device)
	Input.flush_buffered_events()
	await wait_frames(1)


func _lines() -> PackedStringArray:
	return _panel.text().split("\n")


func test_every_connected_input_is_listed_by_name_and_none_marked_before_a_note() -> void:
	assert_eq(_panel.inputs, PackedStringArray([SEABOARD, LINNSTRUMENT]))
	var lines := _lines()
	assert_eq(lines[0], SEABOARD)
	assert_eq(lines[1], LINNSTRUMENT)
	assert_false(MidiInputs.HEARD_MARK in _panel.text(), "nothing heard yet")


func test_a_note_marks_the_input_it_came_from() -> void:
	await _note_from(1)
	assert_eq(_panel.heard, 1)
	assert_eq(_lines()[0], SEABOARD, "the other input unmarked")
	assert_eq(_lines()[1], LINNSTRUMENT + MidiInputs.HEARD_MARK)
	await _note_from(0)
	assert_eq(_lines()[0], SEABOARD + MidiInputs.HEARD_MARK, "the mark follows the latest note")
	assert_eq(_lines()[1], LINNSTRUMENT)


func test_it_says_plainly_when_no_instrument_is_connected() -> void:
	_connected = PackedStringArray()
	_panel.refresh()
	assert_eq(_panel.text(), MidiInputs.NONE_CONNECTED)
	assert_true("No MIDI instrument is connected" in _panel.text())


func test_an_instrument_plugged_in_later_shows_up_on_the_next_scan() -> void:
	_connected = PackedStringArray()
	_panel.refresh()
	var reopened := [0]
	_panel.reopen_inputs = func() -> void: reopened[0] += 1
	_connected = PackedStringArray([LINNSTRUMENT])
	await get_tree().create_timer(MidiInputs.RESCAN_SECONDS * 1.5).timeout
	assert_eq(_panel.text().split("\n")[0], LINNSTRUMENT)
	assert_eq(reopened[0], 1, "reopened while none was connected, then not again")


func test_unplugging_the_heard_input_clears_the_mark() -> void:
	await _note_from(1)
	_connected = PackedStringArray([SEABOARD])
	_panel.refresh()
	assert_eq(_panel.heard, -1)
	assert_false(MidiInputs.HEARD_MARK in _panel.text())


func test_the_computer_keys_and_a_played_file_mark_no_input() -> void:
	await _note_from(-1)  # the demo's computer keys
	assert_eq(_panel.heard, -1)
	var own := [true]
	_panel.own_notes = func() -> bool: return own[0]
	await _note_from(0)  # a MIDI file played live sends its notes as input 0
	assert_eq(_panel.heard, -1, "a file's notes are not an instrument's")
	own[0] = false
	await _note_from(0)
	assert_eq(_panel.heard, 0)


func test_an_unnamed_input_still_shows() -> void:
	_connected = PackedStringArray(["", SEABOARD])
	_panel.refresh()
	assert_eq(_lines()[0], "(unnamed input)")


func test_a_list_that_is_not_names_is_reported_and_shown_as_none() -> void:
	expect_engine_error("the MIDI input list is int")
	_panel.list_inputs = func() -> int: return 3
	_panel.refresh()
	assert_eq(_panel.text(), MidiInputs.NONE_CONNECTED)
