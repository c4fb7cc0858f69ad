<?xml version="1.0" encoding="UTF-8" ?>
<class name="MusicGestureModifier3D" inherits="SkeletonModifier3D" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		Moves a humanoid's upper body to music: head bobs, sways, lifts and breathing.
	</brief_description>
	<description>
		Add it as a child of a [Skeleton3D] whose bones use [SkeletonProfileHumanoid] names (Hips, Spine, Chest, UpperChest, Neck, Head, and the shoulders, arms and hands). It runs after any [AnimationPlayer] or [AnimationTree] on the same skeleton, so its gestures are added on top of the base animation, scaled by [member SkeletonModifier3D.influence].
		Point [member source] at the [AudioStreamPlayer] playing the music and tune the gestures with a [GestureProfile]: head bob on the beat (anticipating it), torso sway, lift on sustained loud notes, pitch following, phrase postures, shoulder shrugs on accents, breathing. The bones' own rest axes do not matter: any humanoid rig moves the same. Even in silence the character breathes, so it is never frozen.
	</description>
	<tutorials>
	</tutorials>
	<methods>
		<method name="bake_animation">
			<return type="Animation" />
			<param index="0" name="stream" type="AudioStream" />
			<param index="1" name="fps" type="int" default="30" />
			<description>
				The gestures this modifier makes to [param stream], as an [Animation] you can edit and play without Cadenza: a rotation track for every mapped bone and a position track for the hips, keyed [param fps] times a second from the bones' rests, as long as the stream. Uses [member profile], [member expressiveness] and [member bone_map] as they are now. The same stream and settings bake the same keys. Track paths start from the skeleton's scene root.
			</description>
		</method>
		<method name="get_features" qualifiers="const">
			<return type="Dictionary" />
			<description>
				The music features of the latest frame the gestures stepped on, by channel name (as in the feature schema: [code]rms[/code], [code]beat[/code], [code]tempo[/code], [code]pitch[/code], ...).
			</description>
		</method>
		<method name="get_missing_bones" qualifiers="const">
			<return type="PackedStringArray" />
			<description>
				Returns the canonical joints (SkeletonProfileHumanoid names) the parent skeleton lacks. Gestures on those joints are skipped.
			</description>
		</method>
		<method name="reset">
			<return type="void" />
			<description>
				Returns to the start of the performance: gesture time restarts at zero and the skeleton's bones are looked up again.
			</description>
		</method>
	</methods>
	<members>
		<member name="bone_map" type="BoneMap" setter="set_bone_map" getter="get_bone_map">
			Maps the canonical joints (SkeletonProfileHumanoid names) to the skeleton's own bone names, for rigs named otherwise (Mixamo, Blender, ...). A joint the map leaves empty is looked up by its humanoid name.
		</member>
		<member name="expressiveness" type="float" setter="set_expressiveness" getter="get_expressiveness" default="1.0">
			This character's scale of every gesture but breathing, on top of the profile's own [member GestureProfile.mix_expressiveness] (their product, at most 2): 0 is still, 1 as the profile says, 2 twice as large. Lets characters share a profile and still differ.
		</member>
		<member name="midi_input" type="bool" setter="set_midi_input" getter="get_midi_input" default="false">
			Listen to notes played live on a MIDI instrument ([InputEventMIDI], from every input [method OS.open_midi_inputs] opens): whenever the [member source] player is not playing, the notes' melody, dynamics, onsets and the beat found in their timing drive the gestures. For performers who play special MIDI instruments.
		</member>
		<member name="model" type="String" setter="set_model" getter="get_model" default="&quot;&quot;">
			A learned gesture model ([code].onnx[/code], in Cadenza's model format: models/FORMAT.md in the repository) to mix with the procedural gestures, by [member GestureProfile.mix_learned]. It runs off the main thread: every modifier that uses the same model file shares one worker thread and one onnxruntime session, and their frames step together in one batched run. A file that cannot be used is reported once in the Output panel and as a configuration warning, and the procedural gestures carry on.
		</member>
		<member name="profile" type="Resource" setter="set_profile" getter="get_profile">
			The [GestureProfile] with every gesture's settings; the shipped presets are in [code]res://addons/cadenza/presets/[/code]. Without one, the [code]normal[/code] preset's values are used. Several characters can share one profile.
		</member>
		<member name="source" type="NodePath" setter="set_source" getter="get_source" default="NodePath(&quot;&quot;)">
			The [AudioStreamPlayer] or [AudioStreamPlayer3D] whose music the character moves to. Its stream is analysed ahead of playback on a worker thread, and the gestures follow the position the listener hears, seeks included. Without a source, or while nothing plays, the character breathes.
		</member>
	</members>
	<signals>
		<signal name="beat">
			<param index="0" name="index" type="int" />
			<param index="1" name="strength" type="float" />
			<description>
				A beat of the music at the heard position: [param index] counts the beats signalled since the modifier started (1, 2, 3, ...), [param strength] is the beat's accent, 0 to 1. After a seek, the gestures are warmed up over the music before the new position without signals.
			</description>
		</signal>
		<signal name="onset">
			<param index="0" name="strength" type="float" />
			<description>
				A note or sound starts in the music, with its onset [param strength], 0 to 1.
			</description>
		</signal>
		<signal name="phrase_started">
			<description>
				A new phrase starts (after a silence, or on an onset much stronger than the ones before): the body takes a new posture.
			</description>
		</signal>
		<signal name="skeleton_bound">
			<param index="0" name="mapped_bone_count" type="int" />
			<param index="1" name="missing_bones" type="PackedStringArray" />
			<description>
				Emitted when the modifier has looked up the canonical joints on its skeleton: at the first frame, and again when the skeleton or its bones change. [param missing_bones] names the joints it did not find.
			</description>
		</signal>
	</signals>
</class>
