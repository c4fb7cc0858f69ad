<?xml version="1.0" encoding="UTF-8" ?>
<class name="MidiSequence" inherits="RefCounted" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		The events of a Standard MIDI File, each with its time and as the [InputEventMIDI] an instrument would send.
	</brief_description>
	<description>
		Reads Standard MIDI Files (formats 0 and 1, metrical or SMPTE time) with Cadenza's own reader: every channel event of every track, in time order, with its time in seconds through the file's tempo changes. A note-on with velocity 0 reads as a note-off.
		[code]addons/cadenza/midi_file_player.gd[/code] plays a sequence live, each event through [method Input.parse_input_event] at its own time, so a [MusicGestureModifier3D] with [member MusicGestureModifier3D.midi_input] on follows a file exactly as it follows a player. [method analyze] gives the features the core's offline analysis makes of the same notes, and [method MusicGestureModifier3D.bake_animation] bakes the motion they give.
		[codeblock]
		var song := MidiSequence.new()
		if song.load("res://song.mid") == OK:
		    for i in song.get_event_count():
		        print(song.get_event_time(i), " ", song.get_event(i))
		[/codeblock]
	</description>
	<tutorials>
		<link title="Live MIDI and live audio">https://github.com/cadenza-godot/cadenza/blob/main/README.md#live-midi-and-live-audio</link>
		<link title="Bake an animation">https://github.com/cadenza-godot/cadenza/blob/main/README.md#bake-an-animation</link>
	</tutorials>
	<methods>
		<method name="analyze" qualifiers="const">
			<return type="Array" />
			<param index="0" name="frame_rate" type="int" default="100" />
			<param index="1" name="use_tempo_map" type="bool" default="false" />
			<description>
				The music features of the whole sequence, [param frame_rate] frames a second (1 to 1000) up to [method get_duration]: one [Dictionary] a frame with the keys and meaning of [method MusicGestureModifier3D.get_features]. Frame [code]k[/code] is at [code]k / frame_rate[/code] seconds and sees the events before it. Beats come from the notes, as for live playing, or with [param use_tempo_map] from the file's tempo and time signature. Empty for an empty sequence, or when [param frame_rate] is out of range (with an error).
			</description>
		</method>
		<method name="get_duration" qualifiers="const">
			<return type="float" />
			<description>
				Seconds from the start to the file's last end-of-track; 0 when no file is loaded.
			</description>
		</method>
		<method name="get_event" qualifiers="const">
			<return type="InputEventMIDI" />
			<param index="0" name="index" type="int" />
			<description>
				A new [InputEventMIDI] for event [param index] (0 to [method get_event_count] - 1), filled as Godot's MIDI input fills it: [member InputEventMIDI.pitch] and [member InputEventMIDI.velocity] for notes, [member InputEventMIDI.controller_number] and [member InputEventMIDI.controller_value] for controllers (64 is the sustain pedal), [member InputEventMIDI.pressure] for aftertouch, [member InputEventMIDI.instrument] for a program change, and the 14-bit bend (8192 at rest) in [member InputEventMIDI.pitch]. [code]null[/code], with an error, for an index out of range.
			</description>
		</method>
		<method name="get_event_count" qualifiers="const">
			<return type="int" />
			<description>
				How many channel events the sequence holds.
			</description>
		</method>
		<method name="get_event_time" qualifiers="const">
			<return type="float" />
			<param index="0" name="index" type="int" />
			<description>
				The time of event [param index] in seconds from the start, never less than the event before it. 0, with an error, for an index out of range.
			</description>
		</method>
		<method name="load">
			<return type="int" enum="Error" />
			<param index="0" name="path" type="String" />
			<description>
				Reads the file at [param path] ([code]res://[/code], [code]user://[/code] or a file system path). Returns [constant OK], or [constant ERR_FILE_NOT_FOUND] for a missing file and [constant ERR_PARSE_ERROR] for one that is not a valid MIDI file, after printing why (with the byte where it goes wrong); the sequence is then empty.
			</description>
		</method>
	</methods>
</class>
