<?xml version="1.0" encoding="UTF-8" ?>
<class name="MidiRenderer" inherits="RefCounted" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		Plays a MIDI file into an [AudioStreamWAV], so a scene can play a user's MIDI file and a [MusicGestureModifier3D] can follow it.
	</brief_description>
	<description>
		Renders Standard MIDI Files (formats 0 and 1) with FluidSynth and a General MIDI soundfont, by default the system's FluidR3 GM ([code]/usr/share/sounds/sf2/FluidR3_GM.sf2[/code], Debian's package [code]fluid-soundfont-gm[/code]). The sound is the dry instrument, without reverb or chorus: 44.1 kHz, mono, 16-bit, with 2 seconds after the last event for notes to ring out, and scaled so that its loudest sample is at -3 dBFS. The same file always gives the same samples, the same as [code]cadenza-cli render[/code] writes. This class only has static methods.
		Rendering takes about a second per minute of music; for long files, call it from a [Thread].
		[codeblock]
		var stream := MidiRenderer.render_file("user://song.mid")
		if stream:
		    $AudioStreamPlayer.stream = stream
		    $AudioStreamPlayer.play()
		[/codeblock]
	</description>
	<tutorials>
	</tutorials>
	<methods>
		<method name="render_file" qualifiers="static">
			<return type="AudioStreamWAV" />
			<param index="0" name="path" type="String" />
			<param index="1" name="soundfont" type="String" default="&quot;&quot;" />
			<description>
				Renders the MIDI file at [param path] ([code]res://[/code], [code]user://[/code] or a file system path) with the soundfont file [param soundfont] (empty: the system's FluidR3 GM). Returns [code]null[/code] and prints why when the file is missing or is not a valid MIDI file, when the soundfont cannot be found or loaded, or when the music is longer than an hour.
			</description>
		</method>
	</methods>
</class>
