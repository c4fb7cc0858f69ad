extends VBoxContainer
## The MIDI instruments the demo can hear, as a musician meets them: every connected input by its
## name, the one the latest note came from marked as heard, and a plain sentence when none is
## connected (the computer keys and the bundled piece carry on). Built in code, in the designer
## panel. The list comes from `list_inputs` (OS.get_connected_midi_inputs by default; tests give
## their own), read again every RESCAN_SECONDS so an instrument plugged in later shows up.

## How often the list is read again, in seconds: soon enough after plugging an instrument in.
const RESCAN_SECONDS := 2.0
## How long after its latest note an input still shows as the one heard.
const HEARD_SECONDS := 5.0
const HEARD_MARK := "  <- hearing it"
const NONE_CONNECTED := (
	"No MIDI instrument is connected. Plug one in and it shows here within a few seconds;"
	+ " until then the bundled piece plays, and the computer keys play notes."
)

## Returns the connected inputs' names, index for index as InputEventMIDI.device counts them.
var list_inputs := Callable(OS, "get_connected_midi_inputs")
## Reopens the inputs so a newly plugged instrument is found (Godot opens them once, at the
## modifier's start); null where nothing should be reopened (tests, headless runs).
var reopen_inputs := Callable()
## True while a note comes from the demo itself rather than an instrument (a MIDI file played
## live sends its notes as input 0); null when every note is an instrument's.
var own_notes := Callable()
## The names shown now.
var inputs := PackedStringArray()
## The input the latest note came from (an index into `inputs`), or -1 for none lately.
var heard := -1

var _title := Label.new()
var _list := Label.new()
var _since_scan := 0.0
var _since_note := 0.0


func _init() -> void:
	_title.text = "MIDI in"
	add_child(_title)
	_list.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	add_child(_list)


func _ready() -> void:
	refresh()


## Reads the list again and shows it.
func refresh() -> void:
	var names: Variant = list_inputs.call()
	if not (names is PackedStringArray or names is Array):
		push_error(
			"demo: the MIDI input list is %s, not a list of names" % type_string(typeof(names))
		)
		names = PackedStringArray()
	var fresh := PackedStringArray(names)
	if fresh != inputs:
		inputs = fresh
		if heard >= inputs.size():
			heard = -1
	_show()


## The text the panel shows (tests read it).
func text() -> String:
	return _list.text


func _show() -> void:
	if inputs.is_empty():
		_list.text = NONE_CONNECTED
		return
	var lines := PackedStringArray()
	for index in inputs.size():
		var name := inputs[index] if inputs[index].strip_edges() != "" else "(unnamed input)"
		lines.append(name + (HEARD_MARK if index == heard else ""))
	if heard < 0:
		lines.append("Play a note: the input it comes from is marked.")
	_list.text = "\n".join(lines)


func _input(event: InputEvent) -> void:
	var midi := event as InputEventMIDI
	if midi == null or midi.message != MIDI_MESSAGE_NOTE_ON or midi.velocity == 0:
		return
	if own_notes.is_valid() and own_notes.call():
		return
	_since_note = 0.0
	# The computer keys' notes come from no input (device -1).
	var from := midi.device if midi.device >= 0 and midi.device < inputs.size() else -1
	if from != heard:
		heard = from
		_show()


func _process(delta: float) -> void:
	_since_note += delta
	if heard >= 0 and _since_note > HEARD_SECONDS:
		heard = -1
		_show()
	_since_scan += delta
	if _since_scan < RESCAN_SECONDS:
		return
	_since_scan = 0.0
	# Reopening drops notes held at that moment, so only while nothing is connected.
	if inputs.is_empty() and reopen_inputs.is_valid():
		reopen_inputs.call()
	refresh()
