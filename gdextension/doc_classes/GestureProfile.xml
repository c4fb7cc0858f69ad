<?xml version="1.0" encoding="UTF-8" ?>
<class name="GestureProfile" inherits="Resource" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		Every parameter of Cadenza's procedural gestures, as a resource designers keep and share.
	</brief_description>
	<description>
		A GestureProfile holds the settings of every procedural gesture (head bob, sway, lift, pitch following, phrase postures, shrugs, breathing, the arc over a performance) and of how they are mixed. Assign one to a [MusicGestureModifier3D] to tune a character; the shipped presets are in [code]res://addons/cadenza/presets/[/code] and from [method preset]. The inspector shows the designer's controls first, under Style ([member energy], [member rhythm_versus_melody], [member calm_versus_restless]), and every detailed parameter under Details. Every value is kept within its range. The same parameters, with the same names, are what profile texts and [code]cadenza-cli gestures --profile[/code] use.
	</description>
	<tutorials>
		<link title="Presets and tuning">https://github.com/cadenza-godot/cadenza/blob/main/README.md#presets-and-tuning</link>
	</tutorials>
	<methods>
		<method name="get_integer_parameter" qualifiers="const">
			<return type="int" />
			<param index="0" name="index" type="int" />
			<description>
				The whole-number parameter at [param index] (see [method get_parameter]): [member sway_period_beats] and [member phrase_seed] are int properties over it.
			</description>
		</method>
		<method name="get_parameter" qualifiers="const">
			<return type="float" />
			<param index="0" name="index" type="int" />
			<description>
				The parameter at [param index] in the order profile texts list them (see [method to_text]). The properties are the way to read parameters by name.
			</description>
		</method>
		<method name="get_preset_names" qualifiers="static">
			<return type="PackedStringArray" />
			<description>
				The names of the shipped presets: [code]still[/code] (only necessary motion), [code]normal[/code], [code]exaggerated[/code] and [code]rhythmic[/code] (for strongly rhythmic music).
			</description>
		</method>
		<method name="load_text">
			<return type="int" enum="Error" />
			<param index="0" name="text" type="String" />
			<description>
				Replaces every parameter from a profile text (see [method to_text]). A text that is not a valid profile changes nothing, prints why in the Output panel (with the line) and returns [constant ERR_PARSE_ERROR].
			</description>
		</method>
		<method name="preset" qualifiers="static">
			<return type="GestureProfile" />
			<param index="0" name="name" type="String" />
			<description>
				A new profile holding the preset [param name] (see [method get_preset_names]). For an unknown name prints an error and returns [code]null[/code].
			</description>
		</method>
		<method name="set_integer_parameter">
			<return type="void" />
			<param index="0" name="index" type="int" />
			<param index="1" name="value" type="int" />
			<description>
				Sets the whole-number parameter at [param index] (see [method set_parameter]), clamped to its range.
			</description>
		</method>
		<method name="set_parameter">
			<return type="void" />
			<param index="0" name="index" type="int" />
			<param index="1" name="value" type="float" />
			<description>
				Sets the parameter at [param index] in the order profile texts list them, clamped to its range. The properties are the way to set parameters by name.
			</description>
		</method>
		<method name="to_text" qualifiers="const">
			<return type="String" />
			<description>
				The profile as text: a version line, then one [code]section.name = value[/code] line per parameter, as [code]cadenza-cli gestures --profile FILE[/code] reads it.
			</description>
		</method>
	</methods>
	<members>
		<member name="arc_ramp_in_seconds" type="float" setter="set_parameter" getter="get_parameter" default="10.0">
			How long gestures take to grow from [member arc_start_scale] to full size after the music starts.
		</member>
		<member name="arc_ramp_out_seconds" type="float" setter="set_parameter" getter="get_parameter" default="10.0">
			How long before the end of a performance of known length (baking, offline) gestures shrink back. Live performances have no known end.
		</member>
		<member name="arc_start_scale" type="float" setter="set_parameter" getter="get_parameter" default="0.4">
			How big gestures are at the start (and end) of a performance, as a share of their full size.
		</member>
		<member name="arc_weight" type="float" setter="set_parameter" getter="get_parameter" default="0.0">
			How much the arc over a performance shapes the gestures: 0 turns it off, 1 applies it fully.
		</member>
		<member name="breathing_breaths_per_minute" type="float" setter="set_parameter" getter="get_parameter" default="14.0">
			Breathing rate. Changing it changes the speed of breathing, never where the chest is.
		</member>
		<member name="breathing_depth_degrees" type="float" setter="set_parameter" getter="get_parameter" default="2.0">
			How far the chest rises with each breath. Breathing is independent of the mix: only 0 here stops it, so a character is never frozen.
		</member>
		<member name="calm_versus_restless" type="float" setter="set_calm_versus_restless" getter="get_calm_versus_restless" default="0.5">
			How soon and how quickly the body reacts to the music, and how often it changes posture. Towards 0 (calm) it takes a new posture only after a long silence and settles into it slowly, rises into a lift slowly, lets its shoulders sink slowly after a shrug, sways over a whole bar and breathes slower. Towards 1 (restless) a short breath or a strong accent starts a new posture, taken quickly, the sway turns on every beat and the breathing quickens. Its timings are 2.5 times the defaults at 0 and 2.5 times quicker at 1 (the lift's and the breathing's, about 1.6 times); at 0.5 they are the defaults. Moving it writes [member lift_response_seconds], [member phrase_silence_seconds], [member phrase_onset_strength], [member phrase_settle_seconds], [member shrug_release_seconds], [member sway_period_beats] (4 beats below 0.25, 1 above 0.75), [member sway_free_period_seconds] and [member breathing_breaths_per_minute]; one changed afterwards changes only itself, and this stays where it was set. Measured in [code]tests/unit/test_designer_layer.cpp[/code], after a silence the body has taken half of its new posture and rise in 1.22 s at 0, 0.66 s at 0.5 and 0.45 s at 1, moving as much as at 0.5 within a tenth.
		</member>
		<member name="dynamics_loud_db" type="float" setter="set_parameter" getter="get_parameter" default="-12.0">
			The envelope level, in dBFS, at and above which gestures have their full size.
		</member>
		<member name="dynamics_quiet_db" type="float" setter="set_parameter" getter="get_parameter" default="-50.0">
			The envelope level, in dBFS, at and below which the music counts as quiet: gestures that follow loudness are still.
		</member>
		<member name="dynamics_relative" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			1: loudness is relative to the performance's own recent range (its loud passages over the last half minute or so), so a quiet recording, a quiet bus, a microphone at modest gain or a soft player on MIDI moves as the same music played loud; the envelope is shifted so that the performance's loud passages read as [member dynamics_loud_db] (a quiet performance lifted, a loud one such as MIDI's full velocities lowered, so its soft passages read as soft), and a soft player's strongest notes are lifted to a forte's velocity. Silence, and a steady noise floor, are never lifted. 0: the envelope's dBFS and the notes' velocities are used as they are. Between: that share of the lift.
		</member>
		<member name="energy" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How much the whole body moves: every gesture but breathing, and the learned model's motion, scale with it. 0 leaves only breathing, 1 moves as the details say, 2 twice as much. Measured on the song of [code]tests/unit/test_designer_layer.cpp[/code], the mean joint speed goes from 0.46 rad/s at 1 to 0.91 at 2, and how closely the body follows the beat or the melody and how soon it responds stay as they were. Profile texts call it [code]mix.expressiveness[/code].
		</member>
		<member name="head_bob_accent_weight" type="float" setter="set_parameter" getter="get_parameter" default="0.5">
			0: every beat gets the same nod; 1: the nod's depth is proportional to the beat's accent.
		</member>
		<member name="head_bob_depth_degrees" type="float" setter="set_parameter" getter="get_parameter" default="6.0">
			How far the head nods into a beat at full accent and loudness.
		</member>
		<member name="head_bob_lead_seconds" type="float" setter="set_parameter" getter="get_parameter" default="0.015">
			How far ahead of the beat the nod reaches its lowest point, where it stops: players anticipate the beat rather than react to it.
		</member>
		<member name="head_bob_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			The head bob's share of the mix. The head nods into every beat while the music plays; once the sound has rested for a beat and a half, no nod begins until it plays again.
		</member>
		<member name="lift_hold_seconds" type="float" setter="set_parameter" getter="get_parameter" default="0.4">
			How long a loud note must ring, with no new onset, before the body lifts.
		</member>
		<member name="lift_lean_degrees" type="float" setter="set_parameter" getter="get_parameter" default="5.0">
			How far the torso leans back (and the chin rises) on a sustained loud note.
		</member>
		<member name="lift_response_seconds" type="float" setter="set_parameter" getter="get_parameter" default="0.8">
			How quickly the body rises into the lift and settles out of it.
		</member>
		<member name="lift_rise_centimetres" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How far the whole body rises on a sustained loud note.
		</member>
		<member name="lift_threshold" type="float" setter="set_parameter" getter="get_parameter" default="0.6">
			The loudness level (0 to 1, see the dynamics settings) above which a held note counts as loud.
		</member>
		<member name="lift_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			The lift's share of the mix.
		</member>
		<member name="mix_expressiveness" type="float" setter="set_parameter" getter="get_parameter">
			The name [member energy] had before: profiles saved with it load as they played. It is neither shown in the inspector nor saved.
		</member>
		<member name="mix_head" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How much the gestures move the head and neck.
		</member>
		<member name="mix_learned" type="float" setter="set_parameter" getter="get_parameter" default="0.3">
			The learned model's share of the mix (see [member MusicGestureModifier3D.model]): 0 leaves it out. The mix takes the model's motion around the character's own pose, smoothed, not its posture. The default is low because the shipped model's motion is not timed to the notes: at 1 it would drown the procedural gestures that are (training/README.md measures it).
		</member>
		<member name="mix_left_arm" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How much the gestures move the left shoulder and arm.
		</member>
		<member name="mix_procedural" type="float" setter="set_procedural_share" getter="get_procedural_share">
			The procedural gestures' share of the mix in profiles saved before, no longer a factor of its own: a gesture's size is its depth times its weight and [member energy]. A value set here, as an old file sets it, is folded into the seven gesture weights before they are next read, in whichever order the file has its lines ([member head_bob_weight] 1.5 with this 0.5 reads as 0.75), and the weights then hold it. It reads as 1 and is neither shown nor saved.
		</member>
		<member name="mix_response_seconds" type="float" setter="set_parameter" getter="get_parameter" default="0.25">
			How quickly the body follows a change of any setting, so dragging a slider never makes it jump.
		</member>
		<member name="mix_right_arm" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How much the gestures move the right shoulder and arm.
		</member>
		<member name="mix_torso" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How much the gestures move the hips, spine and chest.
		</member>
		<member name="phrase_amplitude_degrees" type="float" setter="set_parameter" getter="get_parameter" default="3.0">
			How far a new phrase's posture (a lean, a turn, a head tilt) can be from neutral.
		</member>
		<member name="phrase_onset_strength" type="float" setter="set_parameter" getter="get_parameter" default="0.95">
			An onset at least this strong (0 to 1), and much stronger than the ones before, starts a new phrase.
		</member>
		<member name="phrase_seed" type="int" setter="set_integer_parameter" getter="get_integer_parameter" default="1">
			Which postures the phrases take; the same seed and music give the same postures.
		</member>
		<member name="phrase_settle_seconds" type="float" setter="set_parameter" getter="get_parameter" default="1.2">
			How long the body takes to settle into a new phrase's posture.
		</member>
		<member name="phrase_silence_seconds" type="float" setter="set_parameter" getter="get_parameter" default="0.8">
			A silence at least this long before a sound starts a new phrase; a silence this long also returns the posture to neutral.
		</member>
		<member name="phrase_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			The phrase posture shifts' share of the mix. A new posture is taken at the start of a phrase; while the sound rests (a beat and a half of silence, a second where there is no beat) the body relaxes to its own pose, and takes the phrase's posture up again if the phrase plays on.
		</member>
		<member name="pitch_follow_head_degrees_per_octave" type="float" setter="set_parameter" getter="get_parameter" default="3.0">
			How far the head tilts up for a melody an octave above the recent notes (and down for one below).
		</member>
		<member name="pitch_follow_memory_seconds" type="float" setter="set_parameter" getter="get_parameter" default="2.0">
			How far back the recent notes that pitch is compared with reach.
		</member>
		<member name="pitch_follow_shoulder_degrees_per_octave" type="float" setter="set_parameter" getter="get_parameter" default="1.5">
			How far the shoulders rise for a melody an octave above the recent notes.
		</member>
		<member name="pitch_follow_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			Pitch following's share of the mix.
		</member>
		<member name="pulse_depth_degrees" type="float" setter="set_parameter" getter="get_parameter" default="10.0">
			How far the upper body rocks with the notes, from the forward end of the rock to the back, at full strength and loudness.
		</member>
		<member name="pulse_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			The note pulse's share of the mix: the upper body rocks forward and back, one stroke per note (per group of notes in a fast run, whose time it keeps through notes an onset detector did not hear), and turns (is still for an instant) on the notes, so the motion keeps time with what is played without needing a tempo.
		</member>
		<member name="rhythm_versus_melody" type="float" setter="set_rhythm_versus_melody" getter="get_rhythm_versus_melody" default="0.5">
			What the body follows. Towards 0 it keeps the beat: it nods into the beats, rocks with the notes, sways, and shrugs on accents, and hardly follows the tune. Towards 1 it follows the melody and its phrasing: the head and shoulders rise and fall with the melody's pitch, the body lifts on held notes and takes a new posture with each phrase, and the beat's gestures grow small. The whole body moves about as much all along (its mean joint speed within a quarter of that at 0.5). Moving it writes the gesture weights: [member head_bob_weight], [member pulse_weight], [member sway_weight] and [member shrug_weight] 1.2 at 0, 1 at 0.5, 0.7 at 1; [member pitch_follow_weight], [member lift_weight] and [member phrase_weight] 0.2, 1 and 2. A weight changed afterwards changes only itself, and this stays where it was set. Measured on the song of [code]tests/unit/test_designer_layer.cpp[/code], the correlation of the head's pitch with the melody's goes from 0.07 at 0 to 0.62 at 1, and the share of the head's nodding that repeats bar after bar from 0.72 to 0.12.
		</member>
		<member name="shrug_lift_degrees" type="float" setter="set_parameter" getter="get_parameter" default="1.2">
			How far the shoulders lift on a strong accent in loud music.
		</member>
		<member name="shrug_release_seconds" type="float" setter="set_parameter" getter="get_parameter" default="0.35">
			How long the shoulders take to sink back after an accent.
		</member>
		<member name="shrug_threshold" type="float" setter="set_parameter" getter="get_parameter" default="0.6">
			The accent or onset strength (0 to 1) that starts a shrug.
		</member>
		<member name="shrug_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			The shoulder shrugs' share of the mix.
		</member>
		<member name="style_calm_versus_restless" type="float" setter="set_parameter" getter="get_parameter" default="0.5">
			Where [member calm_versus_restless] stood, as saved files keep it: setting this moves only the slider, not the fields the macro writes (a file holds those itself). Set [member calm_versus_restless] to move the macro. Not shown in the inspector.
		</member>
		<member name="style_rhythm_versus_melody" type="float" setter="set_parameter" getter="get_parameter" default="0.5">
			Where [member rhythm_versus_melody] stood, as saved files keep it: setting this moves only the slider, not the fields the macro writes (a file holds those itself). Set [member rhythm_versus_melody] to move the macro. Not shown in the inspector.
		</member>
		<member name="sway_amplitude_degrees" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			How far the torso sways to each side in loud music; quieter music sways less.
		</member>
		<member name="sway_free_period_seconds" type="float" setter="set_parameter" getter="get_parameter" default="4.0">
			The sway's period when [member sway_period_beats] is 0.
		</member>
		<member name="sway_period_beats" type="int" setter="set_integer_parameter" getter="get_integer_parameter" default="2">
			The sway's period: Free (0), swaying every [member sway_free_period_seconds]; or 1, 2 or 4 beats (3, set from a script, counts as 4, so sways stay on the bar).
		</member>
		<member name="sway_twist" type="float" setter="set_parameter" getter="get_parameter" default="0.3">
			The share of the sway that turns the torso rather than tilting it sideways.
		</member>
		<member name="sway_weight" type="float" setter="set_parameter" getter="get_parameter" default="1.0">
			The torso sway's share of the mix. Once the sound has rested for a beat and a half the sway stops at its next turn and settles to the middle; when the music comes back it rocks on from there as the beat clock reaches the same turn of the bar.
		</member>
	</members>
</class>
