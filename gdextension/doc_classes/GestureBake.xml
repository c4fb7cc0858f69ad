<?xml version="1.0" encoding="UTF-8" ?>
<class name="GestureBake" inherits="RefCounted" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		A bake of a modifier's gestures to an [Animation], made a slice at a time.
	</brief_description>
	<description>
		Made by [method MusicGestureModifier3D.start_bake]. A stream is analysed on a worker thread (a [MidiSequence] is analysed at once); each [method process] call turns the music analysed so far into keys, for at most the time it is given, so an editor dialog or a loading screen can show [method get_progress] and stay responsive. The keys are the same as [method MusicGestureModifier3D.bake_animation] gives, however the work is sliced. Dropping the last reference stops the bake.
		[codeblock]
		var bake: GestureBake = modifier.start_bake(player.stream, 30)
		while not bake.process(8.0):
			progress_bar.value = bake.get_progress() * 100.0
			await get_tree().process_frame
		var animation := bake.get_animation()
		[/codeblock]
		[code]addons/cadenza/bake.gd[/code] does this and saves the result as a file.
	</description>
	<tutorials>
		<link title="Bake an animation">https://github.com/cadenza-godot/cadenza/blob/main/README.md#bake-an-animation</link>
	</tutorials>
	<methods>
		<method name="finish">
			<return type="void" />
			<description>
				Waits for the analysis and makes every remaining key.
			</description>
		</method>
		<method name="get_animation" qualifiers="const">
			<return type="Animation" />
			<description>
				The baked animation once the bake is finished; [code]null[/code] before, and when the stream could not be analysed (the Output panel says why).
			</description>
		</method>
		<method name="get_progress" qualifiers="const">
			<return type="float" />
			<description>
				The share of the keys made so far, from 0 to 1.
			</description>
		</method>
		<method name="is_finished" qualifiers="const">
			<return type="bool" />
			<description>
				Whether every key is made (or the bake failed).
			</description>
		</method>
		<method name="process">
			<return type="bool" />
			<param index="0" name="max_msec" type="float" default="10.0" />
			<description>
				Makes keys for up to [param max_msec] milliseconds, fewer when the analysis has not got further. Returns [code]true[/code] once the bake is finished.
			</description>
		</method>
	</methods>
</class>
