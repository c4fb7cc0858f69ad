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
		<link title="Quick start on an imported humanoid">https://github.com/cadenza-godot/cadenza/blob/main/README.md#quick-start-on-an-imported-humanoid</link>
		<link title="Live MIDI and live audio">https://github.com/cadenza-godot/cadenza/blob/main/README.md#live-midi-and-live-audio</link>
		<link title="Bake an animation">https://github.com/cadenza-godot/cadenza/blob/main/README.md#bake-an-animation</link>
		<link title="Ship your game">https://github.com/cadenza-godot/cadenza/blob/main/README.md#ship-your-game</link>
	</tutorials>
	<methods>
		<method name="bake_animation">
			<return type="Animation" />
			<param index="0" name="music" type="RefCounted" />
			<param index="1" name="fps" type="int" default="30" />
			<description>
				The gestures this modifier makes to [param music], an [AudioStream] with a length or a [MidiSequence], as an [Animation] you can edit and play without Cadenza: a rotation track for every mapped bone and a position track for the hips, keyed [param fps] times a second from the bones' rests, as long as the music. A [MidiSequence]'s notes are read as a player's, beats from their timing ([method MidiSequence.analyze]'s frames): the motion is the motion the same file gives played live through [member midi_input]. Uses [member profile], [member expressiveness] and [member bone_map] as they are now. The same stream and settings bake the same keys. Track paths start from the skeleton's scene root.
			</description>
		</method>
		<method name="get_frame_counters" qualifiers="static">
			<return type="Dictionary" />
			<description>
				Returns what every MusicGestureModifier3D together has done so far in this run, for profiling a crowd and for tests of the per-frame path: how many times they looked their [member source] up in the scene ([code]"scene"[/code]), took a shared analysis or clock from Cadenza's registries ([code]"registry"[/code]) and asked a player for its state ([code]"player_queries"[/code]); and the heap allocations ([code]"allocations"[/code]) and locks taken ([code]"locks"[/code]) Cadenza's own code made in their frames and MIDI input. A frame of any number of characters listening to one player asks that player once and looks nothing up; once a source is playing, frames allocate and lock nothing. The allocations and locks are counted only by the Linux debug library ([code]"costs_counted"[/code] is [code]true[/code] there, else both stay 0); Godot's own allocations are not among them.
			</description>
		</method>
		<method name="get_late_predictions" qualifiers="const">
			<return type="int" />
			<description>
				Returns how many of this character's steps since its [member model] was set found the learned model's prediction not ready in time, so that the latest earlier one stood in for it. The model runs on a thread shared by every character using it; a count that grows means that thread does not keep up on this machine (too many characters, or too little CPU). The procedural gestures are never late.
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
		<method name="start_bake">
			<return type="GestureBake" />
			<param index="0" name="music" type="RefCounted" />
			<param index="1" name="fps" type="int" default="30" />
			<description>
				Starts the bake [method bake_animation] makes, as a [GestureBake] that makes its keys a slice at a time, for a progress bar. [code]null[/code], with the reason in the Output panel, when the modifier has no [Skeleton3D] parent, [param music] is neither a stream with a length nor a [MidiSequence] with events, or [param fps] is not 1 to 1000.
			</description>
		</method>
	</methods>
	<members>
		<member name="bone_map" type="BoneMap" setter="set_bone_map" getter="get_bone_map">
			Maps the canonical joints (SkeletonProfileHumanoid names) to the skeleton's own bone names, for rigs named otherwise (Mixamo, Blender, ...). A joint the map leaves empty is looked up by its humanoid name.
		</member>
		<member name="bus" type="StringName" setter="set_bus" getter="get_bus" default="&amp;&quot;&quot;">
			An audio bus to listen to live when no [member source] is set (the inspector shows it only then): whatever plays on it, a microphone, a game's music bus. The modifier adds an [AudioEffectCapture] at the end of the bus's effects while it listens (one for every modifier on that bus, since they share one analysis) and removes it when the last one stops; you never edit the bus yourself. Live audio cannot be analysed ahead, so the gestures follow it with the feature engine's latency (about 25 ms) less the output latency. The capture is added only in the running game, never in the editor, where it could be saved into the project's bus layout.
		</member>
		<member name="editor_preview" type="bool" setter="set_editor_preview" getter="is_editor_preview_enabled" default="true">
			Move the skeleton in the editor while the [member source] player plays (press its Playing box), to tune the profile without running the game. Off: the editor shows the base pose.
		</member>
		<member name="expressiveness" type="float" setter="set_expressiveness" getter="get_expressiveness" default="1.0">
			This character's scale of every gesture but breathing, on top of the profile's own [member GestureProfile.energy] (their product, at most 2): 0 is still, 1 as the profile says, 2 twice as large. Not shown in the inspector, and kept for the scenes and scripts that set it: to make one character move less, lower its [member SkeletonModifier3D.influence]; to change how a character moves, give it its own profile.
		</member>
		<member name="features" type="Dictionary" setter="" getter="get_features" default="{ &quot;beat&quot;: 0.0, &quot;beat_accent&quot;: 0.0, &quot;beat_phase&quot;: 0.0, &quot;envelope&quot;: 0.0, &quot;loudness&quot;: 0.0, &quot;mfcc_0&quot;: 0.0, &quot;mfcc_1&quot;: 0.0, &quot;mfcc_10&quot;: 0.0, &quot;mfcc_11&quot;: 0.0, &quot;mfcc_12&quot;: 0.0, &quot;mfcc_13&quot;: 0.0, &quot;mfcc_14&quot;: 0.0, &quot;mfcc_15&quot;: 0.0, &quot;mfcc_2&quot;: 0.0, &quot;mfcc_3&quot;: 0.0, &quot;mfcc_4&quot;: 0.0, &quot;mfcc_5&quot;: 0.0, &quot;mfcc_6&quot;: 0.0, &quot;mfcc_7&quot;: 0.0, &quot;mfcc_8&quot;: 0.0, &quot;mfcc_9&quot;: 0.0, &quot;mfcc_delta_0&quot;: 0.0, &quot;mfcc_delta_1&quot;: 0.0, &quot;mfcc_delta_10&quot;: 0.0, &quot;mfcc_delta_11&quot;: 0.0, &quot;mfcc_delta_12&quot;: 0.0, &quot;mfcc_delta_13&quot;: 0.0, &quot;mfcc_delta_14&quot;: 0.0, &quot;mfcc_delta_15&quot;: 0.0, &quot;mfcc_delta_2&quot;: 0.0, &quot;mfcc_delta_3&quot;: 0.0, &quot;mfcc_delta_4&quot;: 0.0, &quot;mfcc_delta_5&quot;: 0.0, &quot;mfcc_delta_6&quot;: 0.0, &quot;mfcc_delta_7&quot;: 0.0, &quot;mfcc_delta_8&quot;: 0.0, &quot;mfcc_delta_9&quot;: 0.0, &quot;note_density&quot;: 0.0, &quot;onset&quot;: 0.0, &quot;onset_strength&quot;: 0.0, &quot;pitch&quot;: 0.0, &quot;pitch_change&quot;: 0.0, &quot;pitch_confidence&quot;: 0.0, &quot;rms&quot;: 0.0, &quot;spectral_centroid&quot;: 0.0, &quot;spectral_flux&quot;: 0.0, &quot;tempo&quot;: 0.0, &quot;tempo_confidence&quot;: 0.0, &quot;voiced&quot;: 0.0 }">
			The music features of the latest frame the gestures stepped on, by channel name (as in the feature schema: [code]rms[/code], [code]beat[/code], [code]tempo[/code], [code]pitch[/code], ...). Shown live in the inspector; never saved.
		</member>
		<member name="gesture_weights" type="Dictionary" setter="" getter="get_gesture_weights" default="{ &quot;arc_weight&quot;: 0.0, &quot;head_bob_weight&quot;: 1.0, &quot;lift_weight&quot;: 1.0, &quot;mix_expressiveness&quot;: 1.0, &quot;mix_head&quot;: 1.0, &quot;mix_learned&quot;: 0.3, &quot;mix_left_arm&quot;: 1.0, &quot;mix_procedural&quot;: 1.0, &quot;mix_right_arm&quot;: 1.0, &quot;mix_torso&quot;: 1.0, &quot;phrase_weight&quot;: 1.0, &quot;pitch_follow_weight&quot;: 1.0, &quot;pulse_weight&quot;: 1.0, &quot;shrug_weight&quot;: 1.0, &quot;sway_weight&quot;: 1.0 }">
			The mix shares ([code]mix_learned[/code], and [code]mix_expressiveness[/code], the profile's [member GestureProfile.energy], with [member expressiveness] applied), region masks ([code]mix_head[/code], ...) and gesture weights ([code]head_bob_weight[/code], ...) the gestures use now, by [GestureProfile] property name. They glide to a changed profile over [member GestureProfile.mix_response_seconds], so this shows where they are on the way. Shown live in the inspector; never saved.
		</member>
		<member name="midi_input" type="bool" setter="set_midi_input" getter="is_midi_input_enabled" default="false">
			Listen to notes played live on a MIDI instrument ([InputEventMIDI], from every input [method OS.open_midi_inputs] opens): whenever the [member source] player is not playing, the notes' melody, dynamics, onsets and the beat found in their timing drive the gestures. For performers who play special MIDI instruments. Each event is timed when it reaches the modifier (an [InputEventMIDI] has no time stamp), to within a frame, and moves the bones in that frame; tempo and beats follow the playing as it speeds up, slows down, pauses and resumes. The sustain pedal (controller 64), All Notes Off (123) and All Sound Off (120) work as on an instrument, and a note held 20 s without its note-off is taken as lost. To play a MIDI file this way, use [MidiSequence] with [code]addons/cadenza/midi_file_player.gd[/code]. On Linux, MIDI instruments are opened only under the ALSA or PulseAudio audio driver: Godot's Linux MIDI input needs the library those drivers load, and opening it under another (the Dummy driver of [code]--headless[/code]) would crash the game; the configuration warning then says why no input is connected, and notes sent through [Input] still reach it.
		</member>
		<member name="model" type="GestureModel" setter="set_model" getter="get_model">
			A learned gesture model, a [GestureModel] loaded from an [code].onnx[/code] file (drag [code]res://addons/cadenza/models/default.onnx[/code] from the FileSystem dock into this slot), to mix with the procedural gestures, by [member GestureProfile.mix_learned]. It runs off the main thread: every modifier that uses the same model file shares one worker thread and one onnxruntime session, and their frames step together in one batched run. Its prediction from a feature frame joins the mix 4 frames (40 ms) later, live and in a bake alike, so a bake is what the modifier plays. Under Godot's movie writer ([code]--write-movie[/code]) it runs in step on the main thread instead, and the [member source]'s analysis is waited for, so a render is the same every time, however busy the machine. A model that cannot be used is reported once in the Output panel and as a configuration warning, and the procedural gestures carry on. Scenes saved when this property held the file's path still load: the path is read as the [GestureModel] of that file (and setting a path from a script, [code]set("model", path)[/code], reads the file again now).
		</member>
		<member name="profile" type="GestureProfile" setter="set_profile" getter="get_profile">
			The [GestureProfile] with every gesture's settings; the shipped presets are in [code]res://addons/cadenza/presets/[/code]. Without one, the [code]normal[/code] preset's values are used. Several characters can share one profile.
		</member>
		<member name="source" type="NodePath" setter="set_source" getter="get_source" default="NodePath(&quot;&quot;)">
			The [AudioStreamPlayer] or [AudioStreamPlayer3D] whose music the character moves to. A stream with a length is analysed ahead of playback on a worker thread, and the gestures follow the position the listener hears, seeks included. A stream without one ([AudioStreamMicrophone], [AudioStreamGenerator]) is listened to live on the player's bus, as [member bus] describes. Without a source, or while nothing plays, the character breathes.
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
