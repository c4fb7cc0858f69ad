@icon("res://addons/cadenza/icons/MidiFilePlayer.svg")
class_name MidiFilePlayer
extends Node
## Plays a MIDI file live: each of its events goes to Input.parse_input_event at its own time, as
## an instrument's would, so a MusicGestureModifier3D with midi_input on (and any script reading
## InputEventMIDI) follows the file exactly as it follows a player. The events are flushed at once
## (Input.flush_buffered_events), so they reach _input in the frame they are due, not the next.
## Stopping, or reaching the end, lifts the sustain pedal and releases every note on the channels
## the file used, so nothing is left sounding.

## Emitted after the last event has been sent.
signal finished

## The file to play (res://, user:// or a file system path), read when it is set.
@export_file("*.mid", "*.midi") var path := "":
	set(value):
		path = value
		stop()
		sequence = MidiSequence.new()
		if path != "":
			sequence.load(path)
## Starts playing when the node enters the tree.
@export var autoplay := false

## The events being played (empty when the file could not be read: the Output panel says why).
var sequence := MidiSequence.new()
## Seconds into the file.
var position := 0.0
var playing := false

var _next_event := 0
var _channels_used := 0  # a bit per MIDI channel


func _ready() -> void:
	if autoplay:
		play()


func _process(delta: float) -> void:
	if playing:
		advance(delta)


## Plays from `from_seconds` (events before it are skipped).
func play(from_seconds := 0.0) -> void:
	stop()
	position = from_seconds
	_next_event = 0
	while (
		_next_event < sequence.get_event_count() and sequence.get_event_time(_next_event) < position
	):
		_next_event += 1
	playing = true


## Stops, releasing every note the file played.
func stop() -> void:
	if not playing:
		return
	playing = false
	for channel in 16:
		if _channels_used & (1 << channel):
			_send(_control(channel, 64, 0))  # sustain pedal up
			_send(_control(channel, 123, 0))  # all notes off
	Input.flush_buffered_events()
	_channels_used = 0


## Moves on `delta` seconds, sending the events that fall due; _process calls it while playing.
## Call it yourself instead (with process_mode disabled) to drive playback from your own clock.
func advance(delta: float) -> void:
	if not playing:
		return
	position += delta
	var sent := false
	while _next_event < sequence.get_event_count():
		if sequence.get_event_time(_next_event) > position:
			break
		var event := sequence.get_event(_next_event)
		_channels_used |= 1 << event.channel
		_send(event)
		sent = true
		_next_event += 1
	if sent:
		Input.flush_buffered_events()
	if _next_event >= sequence.get_event_count():
		stop()
		finished.emit()


func _send(event: InputEventMIDI) -> void:
	Input.parse_input_event(event)


## One note message into Input as a MIDI driver sends it (a note off with velocity 0): the path an
## instrument's notes take to every modifier with midi_input.
static func send_note(message: MIDIMessage, pitch: int, velocity := 0, device := 0) -> void:
	var event := InputEventMIDI.new()
	event.device = device
	event.message = message
	event.pitch = pitch
	event.velocity = velocity
	Input.parse_input_event(event)


static func _control(channel: int, controller: int, value: int) -> InputEventMIDI:
	var event := InputEventMIDI.new()
	event.message = MIDI_MESSAGE_CONTROL_CHANGE
	event.channel = channel
	event.controller_number = controller
	event.controller_value = value
	return event
