extends "../godot_runner/test_case.gd"
## The demo scene (res://demo/stage.tscn): the pianist's rig and seated pose, live notes from the
## computer keyboard, the designer panel, the thesis view and the music it opens.

const ClickTrack := preload("click_track.gd")
const Stage := preload("res://demo/stage.gd")
const Framing := preload("res://demo/framing.gd")
const Overlay := preload("res://demo/overlay.gd")
const SINGER_BONE_MAP := preload("res://demo/singer_bone_map.tres")
const CLICKS := "user://cadenza_demo_clicks.wav"

var _stage: Node3D


# One stage for every test: each MusicGestureModifier3D with midi_input opens the MIDI inputs when
# it becomes ready, and Godot's ALSA driver reports an error when they are opened a second time.
func before_all() -> void:
	ClickTrack.make(120.0, 6.0).save_to_wav(CLICKS)
	_stage = load("res://demo/stage.tscn").instantiate()
	_stage.options = Stage.parse_options(["--music", ProjectSettings.globalize_path(CLICKS)])
	add_child(_stage)
	await wait_frames(2)


func after_all() -> void:
	_stage.music.stop()
	_stage.free()
	DirAccess.remove_absolute(CLICKS)


## Each test starts from the scene as it opened: its preset, the body, the music from the start.
func before_each() -> void:
	var panel: PanelContainer = _stage.panel
	panel.apply_preset(_preset_index("Normal"))
	panel.thesis_toggle.button_pressed = false
	_stage.load_music(ProjectSettings.globalize_path(CLICKS))
	await wait_frames(2)


func test_the_pianist_has_every_canonical_joint_and_nothing_to_warn_about() -> void:
	assert_eq(_stage.modifier.get_missing_bones(), PackedStringArray())
	# No warning also means the shipped model loaded and the source is a player.
	assert_eq(_stage.modifier._get_configuration_warnings(), PackedStringArray())
	assert_true(_stage.music.playing, "the music opened with --music plays")
	assert_eq(_stage.music_status, "playing " + CLICKS.get_file())


func test_the_hands_rest_on_their_keys_in_front_of_the_body() -> void:
	# Outside the skeleton's update the bones hold the seated pose, without the gestures.
	var skeleton: Skeleton3D = _stage.skeleton
	for side in ["Left", "Right"]:
		var key: int = Stage.LEFT_HAND_KEY if side == "Left" else Stage.RIGHT_HAND_KEY
		var wrist := skeleton.global_transform * _bone_origin(side + "Hand")
		var target: Vector3 = _stage._wrist_above(key)
		assert_true(
			wrist.distance_to(target) < 0.01, "%s wrist %s, key at %s" % [side, wrist, target]
		)
		var shoulder := skeleton.global_transform * _bone_origin(side + "UpperArm")
		var elbow := skeleton.global_transform * _bone_origin(side + "LowerArm")
		assert_true(elbow.y < shoulder.y and elbow.y < wrist.y + 0.1, "%s elbow hangs" % side)
		assert_true(wrist.z > shoulder.z + 0.2, "%s hand reaches forward" % side)
	var piano: Node3D = _stage.piano
	var left := skeleton.global_transform * _bone_origin("LeftHand")
	var right := skeleton.global_transform * _bone_origin("RightHand")
	assert_true(piano.key_position(21).x > piano.key_position(108).x, "the bass is at +X")
	assert_true(left.x > right.x, "so the left hand is at +X, on the lower notes")


func test_computer_keys_reach_the_modifier_as_midi_notes() -> void:
	_stage.play_pause()  # live notes drive the gestures while the music does not play
	var onsets := [0]
	_stage.modifier.onset.connect(func(_strength): onsets[0] += 1)
	var keys := [KEY_A, KEY_S, KEY_D, KEY_F, KEY_G]
	for i in 8:
		_press(keys[i % keys.size()], true)
		await step_skeletons([_stage.skeleton], 0.15)
		_press(keys[i % keys.size()], false)
		await step_skeletons([_stage.skeleton], 0.1)
	assert_true(onsets[0] >= 6, "%d onsets for 8 notes" % onsets[0])
	var pitch: float = _stage.modifier.get_features()["pitch"]
	assert_true(pitch >= 60.0 and pitch <= 67.0, "melody pitch %f (C4 to G4)" % pitch)


func test_a_live_note_pauses_the_recording() -> void:
	assert_true(_stage.music.playing)
	_press(KEY_H, true)
	await wait_frames(2)
	assert_false(_stage.music.playing)
	assert_true(_stage.music.stream_paused, "paused, so play resumes where it was")
	_press(KEY_H, false)


func test_the_recording_plays_on_once_nobody_has_played_for_a_while() -> void:
	_press(KEY_H, true)
	await wait_frames(2)
	_press(KEY_H, false)
	assert_true(_stage.music.stream_paused)
	var timer: Timer = _stage._resume_timer
	assert_almost_eq(timer.time_left, Stage.IDLE_RESUME_SECONDS, 0.5, "waits for the player")
	timer.timeout.emit()
	assert_true(_stage.music.playing, "the bundled piece goes on when nobody plays")


func test_a_pause_the_player_chose_is_kept_when_notes_stop() -> void:
	_stage.play_pause()
	_press(KEY_H, true)
	await wait_frames(2)
	_press(KEY_H, false)
	assert_true(_stage._resume_timer.is_stopped(), "no resume after a pause the player chose")


func test_the_panel_lists_the_midi_inputs_the_system_has() -> void:
	var inputs: VBoxContainer = _stage.panel.midi_inputs
	var connected := OS.get_connected_midi_inputs()
	assert_eq(inputs.inputs, connected)
	if connected.is_empty():
		assert_eq(inputs.text(), inputs.NONE_CONNECTED)
	else:
		assert_eq(inputs.text().split("\n")[0], connected[0])


func test_a_midi_file_opened_plays_live_note_by_note_and_sounds_the_tones() -> void:
	var onsets := [0]
	var count_onset := func(_strength): onsets[0] += 1
	_stage.modifier.onset.connect(count_onset)
	_stage.load_music("res://demo/music/traumerei.mid")
	assert_eq(_stage.music_status, "playing traumerei.mid live, note by note")
	assert_false(_stage.music.playing, "no recording plays")
	assert_true(_stage.is_playing())
	_stage.midi_file.process_mode = Node.PROCESS_MODE_DISABLED  # played by the frames stepped
	await step_skeletons([_stage.skeleton], 2.0, _stage.midi_file.advance)
	_stage.midi_file.process_mode = Node.PROCESS_MODE_INHERIT
	assert_true(onsets[0] >= 2, "%d onsets in 2 s of the piece" % onsets[0])
	assert_true(_stage._notes.playing, "its notes sound the keyboard's tone")
	_stage.play_pause()
	assert_false(_stage.is_playing(), "paused")
	var paused_at: float = _stage.midi_file.position
	_stage.play_pause()
	assert_true(_stage.is_playing(), "resumed")
	assert_eq(_stage.midi_file.position, paused_at, "where it was")
	_stage.modifier.onset.disconnect(count_onset)


func test_there_is_a_control_for_every_profile_setting_the_inspector_shows() -> void:
	var controls: Dictionary = _stage.panel.profile_controls
	var shown := []
	for property in ClassDB.class_get_property_list("GestureProfile", true):
		if not property.usage & PROPERTY_USAGE_EDITOR:
			continue
		if not property.hint in [PROPERTY_HINT_RANGE, PROPERTY_HINT_ENUM]:
			continue
		shown.append(property.name)
		var control: Control = controls.get(property.name)
		assert_not_null(control, "a control for " + property.name)
		var hint: PackedStringArray = property.hint_string.split(",")
		if property.hint == PROPERTY_HINT_ENUM:
			assert_true(control is OptionButton, property.name + " is a choice")
			assert_eq((control as OptionButton).item_count, hint.size(), property.name)
		elif "hide_slider" in hint:
			assert_true(control is SpinBox, property.name + " is a number field")
		else:
			assert_true(control is HSlider, property.name + " is a slider")
			assert_almost_eq((control as Range).min_value, float(hint[0]), 1e-6, property.name)
			assert_almost_eq((control as Range).max_value, float(hint[1]), 1e-6, property.name)
	assert_eq(controls.keys(), shown, "in the inspector's order")
	assert_eq(
		controls.keys().slice(0, 3),
		["energy", "rhythm_versus_melody", "calm_versus_restless"],
		"the designer's controls first"
	)
	assert_true(shown.size() >= 40, "%d settings" % shown.size())
	assert_false(_stage.panel.details_toggle.button_pressed, "the details folded at first")
	assert_false(controls["head_bob_weight"].is_visible_in_tree())
	assert_true(controls["energy"].is_visible_in_tree())


func test_a_style_control_moves_the_details_it_drives() -> void:
	var sliders: Dictionary = _stage.panel.profile_sliders
	sliders["rhythm_versus_melody"].value = 1.0
	var profile: Resource = _stage.modifier.profile
	assert_almost_eq(profile.pitch_follow_weight, 2.0, 1e-6)
	assert_almost_eq(sliders["pitch_follow_weight"].value, 2.0, 1e-6, "the panel shows the change")
	var period: OptionButton = _stage.panel.profile_controls["sway_period_beats"]
	_stage.panel.profile_sliders["calm_versus_restless"].value = 0.0
	assert_eq(period.get_item_text(period.selected), "4 Beats")
	period.select(1)
	period.item_selected.emit(1)
	assert_eq(profile.sway_period_beats, 1)


func test_a_slider_sets_the_characters_own_profile() -> void:
	var slider: HSlider = _stage.panel.profile_sliders["head_bob_depth_degrees"]
	slider.value = 11.0
	assert_almost_eq(_stage.modifier.profile.head_bob_depth_degrees, 11.0, 1e-4)
	var shipped: Resource = load("res://addons/cadenza/presets/normal.tres")
	assert_almost_eq(shipped.head_bob_depth_degrees, 6.0, 1e-4, "the shipped preset is unchanged")


func test_the_preset_picker_applies_a_preset() -> void:
	var panel: PanelContainer = _stage.panel
	var picker: OptionButton = panel.preset_picker
	assert_eq(picker.get_item_text(picker.selected), "Normal", "the scene's preset is shown")
	var exaggerated := _preset_index("Exaggerated")
	assert_true(exaggerated >= 0, "the presets folder offers exaggerated")
	panel.apply_preset(exaggerated)
	assert_eq(_stage.modifier.profile.to_text(), GestureProfile.preset("exaggerated").to_text())
	var slider: HSlider = panel.profile_sliders["head_bob_depth_degrees"]
	var depth: float = _stage.modifier.profile.head_bob_depth_degrees
	assert_almost_eq(slider.value, depth, 1e-4)
	var shown: String = slider.get_meta("value_label").text
	assert_eq(shown, String.num(depth, 3) + " °", "the unit its name says, beside the value")


func test_the_gesture_source_picker_sets_the_mix() -> void:
	var picker: OptionButton = _stage.panel.source_picker
	var weights := {}
	for weight in _stage.panel.GESTURE_WEIGHTS:
		weights[weight] = _stage.modifier.profile.get(weight)
	_stage.modifier.profile.head_bob_weight = 1.3  # tuned: the weights come back as they were
	weights["head_bob_weight"] = 1.3
	for i in [1, 0, 2, 1, 2]:
		picker.select(i)
		picker.item_selected.emit(i)
		var profile: Resource = _stage.modifier.profile
		var text := picker.get_item_text(i)
		var learned := (0.3 if "rocedural" in text else 1.0) if "Learned" in text else 0.0
		assert_almost_eq(profile.mix_learned, learned, 1e-6, text)
		for weight in weights:
			var expected: float = weights[weight] if "rocedural" in text else 0.0
			assert_almost_eq(profile.get(weight), expected, 1e-6, "%s: %s" % [text, weight])
		assert_eq(picker.selected, i, "the picker shows what the profile is")


func test_the_thesis_view_puts_a_sphere_on_each_joint_and_a_stick_to_each_parent() -> void:
	var skeleton: Skeleton3D = _stage.skeleton
	_stage.panel.thesis_toggle.button_pressed = true
	await wait_frames(2)
	var joints: Array[Node] = skeleton.thesis_joints()
	var links: Array[Node] = skeleton.thesis_links()
	assert_eq(joints.size(), CadenzaHumanoid.joint_names().size())
	assert_eq(links.size(), CadenzaHumanoid.joint_names().size() - 1)
	# While the skeleton signals its update, the bones hold the pose with the gestures.
	await skeleton.skeleton_updated
	for joint in joints:
		assert_true(joint.is_visible_in_tree(), joint.name)
		var bone := str(joint.name).trim_prefix("Joint")
		var posed := skeleton.global_transform * _bone_origin(bone)
		assert_true(joint.global_position.distance_to(posed) < 1e-4, bone)
	for body in skeleton.find_children("Body*", "Node3D", false, false):
		assert_false(body.visible, "the mannequin is hidden")


func test_music_that_cannot_be_read_is_reported_and_the_music_goes_on() -> void:
	var playing: AudioStream = _stage.music.stream
	expect_engine_error("is not an audio file (.wav, .ogg, .mp3)")
	_stage.load_music(ProjectSettings.globalize_path("res://project.godot"))
	assert_eq(_stage.music.stream, playing)


func test_options_from_the_command_line() -> void:
	var args := [
		"--music=a.mid", "--no-ui", "--no-gestures", "--thesis-view", "--overlay", "--seconds", "9"
	]
	var expected := {
		"music": "a.mid",
		"ui": false,
		"gestures": false,
		"thesis_view": true,
		"overlay": true,
		"seconds": 9.0,
		"render": false,
		"bake": "",
		"framing": "",
		"self_test": 0.0,
	}
	assert_eq(Stage.parse_options(args), expected)
	var test := Stage.parse_options(["--music", "b.wav", "--self-test=3"])
	assert_eq([test.music, test.self_test, test.ui], ["b.wav", 3.0, false], "a self-test has no UI")
	var video := Stage.parse_options(["--render", "--bake", "/o/p.res", "--framing=/o/f.json"])
	assert_eq(
		[video.render, video.ui, video.bake, video.framing], [true, false, "/o/p.res", "/o/f.json"]
	)
	assert_eq(Stage.parse_options(["--self-test"]).self_test, 5.0)
	assert_false(Stage.parse_options([]).overlay, "no overlay unless asked")
	expect_engine_error("unknown option --fast")
	Stage.parse_options(["--fast"])


func test_the_camera_frames_both_performers_faces_first_and_the_framing_is_written() -> void:
	var framing: Node = Framing.new()
	add_child_autofree(framing)
	var performers := {"pianist": _stage.modifier, "singer": _stage.singer_modifier}
	framing.watch(_stage.get_node("Camera"), performers, {"piano": _stage.piano})
	await wait_frames(5)
	var screen := _stage.get_viewport().get_visible_rect()
	var joints := CadenzaHumanoid.joint_names()
	for name in performers:
		var frames: Array = framing.frames(name)
		assert_true(frames.size() >= 4, "%s: %d frames recorded" % [name, frames.size()])
		for point in frames[-1]:
			assert_true(
				screen.has_point(Vector2(point[0], point[1])), "%s on screen: %s" % [name, point]
			)
		var head: Array = frames[-1][joints.find("Head")]
		var hips: Array = frames[-1][joints.find("Hips")]
		assert_true(head[1] < hips[1], "%s upright: the head above the hips on screen" % name)
	var path := "user://cadenza_framing_test.json"
	assert_eq(framing.save(path), OK)
	var saved: Dictionary = JSON.parse_string(FileAccess.get_file_as_string(path))
	DirAccess.remove_absolute(path)
	assert_eq(saved.joints, Array(joints))
	assert_eq(saved.frames, saved.performers.pianist.frames, "frames: the pianist's, as before")
	for name in performers:
		var performer: Dictionary = saved.performers[name]
		assert_eq(performer.frames.size(), framing.frames(name).size(), name)
		assert_eq(performer.nose.size(), performer.frames.size(), name)
		# The face, not the profile or the back of the head, is towards the audience.
		for facing in performer.facing:
			assert_true(facing > 0.35, "%s faces the camera: cosine %f" % [name, facing])
	var box: Array = saved.regions.piano[-1]
	assert_true(box[0][0] < box[1][0] and box[0][1] < box[1][1], "the piano's box %s" % [box])
	var piano := Rect2(box[0][0], box[0][1], box[1][0] - box[0][0], box[1][1] - box[0][1])
	assert_true(screen.intersects(piano), "the piano is in view")


func test_the_singer_is_a_rig_of_other_bone_names_and_rests_reached_through_a_bone_map() -> void:
	var singer: Skeleton3D = _stage.singer
	var modifier: MusicGestureModifier3D = _stage.singer_modifier
	assert_eq(modifier.bone_map, SINGER_BONE_MAP)
	for joint in CadenzaHumanoid.joint_names():
		var name: String = modifier.bone_map.get_skeleton_bone_name(joint)
		assert_ne(name, joint, "the rig's own name for " + joint)
		assert_eq(singer.find_bone(joint), -1, "no bone is named " + joint)
		var bone := singer.find_bone(name)
		assert_true(bone >= 0, "the rig has %s for %s" % [name, joint])
		var rest := singer.get_bone_global_rest(bone).basis.get_rotation_quaternion()
		var degrees := rad_to_deg(rest.angle_to(Quaternion.IDENTITY))
		assert_true(
			degrees > 5.0, "%s's rest is turned (%f degrees), not identity" % [name, degrees]
		)
	assert_eq(modifier.get_missing_bones(), PackedStringArray())
	assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
	assert_eq(modifier.profile.to_text(), GestureProfile.preset("exaggerated").to_text())
	assert_ne(modifier.profile.to_text(), _stage.modifier.profile.to_text(), "another preset")
	# Without the map the modifier finds none of the rig's bones: the map is what reaches them.
	modifier.bone_map = null
	assert_eq(modifier.get_missing_bones().size(), CadenzaHumanoid.joint_names().size())
	modifier.bone_map = SINGER_BONE_MAP
	assert_eq(modifier.get_missing_bones(), PackedStringArray())


func test_the_singer_moves_to_the_music_that_moves_the_pianist_from_the_same_analysis() -> void:
	var singer: Skeleton3D = _stage.singer
	var modifier: MusicGestureModifier3D = _stage.singer_modifier
	var player: Node = modifier.get_node(modifier.source)
	assert_true(is_same(player, _stage.modifier.get_node(_stage.modifier.source)), "one player")
	assert_true(is_same(player, _stage.music))
	# Outside the skeleton's update the bones hold the standing pose, without the gestures.
	var standing := {}
	var bones := {}
	for joint in ["Spine", "Chest", "UpperChest", "Neck", "Head", "LeftShoulder", "RightShoulder"]:
		var bone := singer.find_bone(modifier.bone_map.get_skeleton_bone_name(joint))
		bones[joint] = bone
		standing[joint] = singer.get_bone_pose_rotation(bone)
	var largest := {}
	var measure := func():
		for joint in bones:
			var pose := singer.get_bone_pose_rotation(bones[joint])
			largest[joint] = maxf(
				largest.get(joint, 0.0), rad_to_deg(pose.angle_to(standing[joint]))
			)
	# Each modifier steps through every feature frame of the music, so one analysis gives both the
	# same onsets, of the same strengths, in the same order.
	var onsets := {"pianist": [], "singer": []}
	var heard := {
		"pianist": func(strength): onsets.pianist.append(strength),
		"singer": func(strength): onsets.singer.append(strength),
	}
	_stage.modifier.onset.connect(heard.pianist)
	modifier.onset.connect(heard.singer)
	singer.skeleton_updated.connect(measure)
	await get_tree().create_timer(2.0).timeout
	singer.skeleton_updated.disconnect(measure)
	_stage.modifier.onset.disconnect(heard.pianist)
	modifier.onset.disconnect(heard.singer)
	for joint in bones:
		assert_true(
			largest.get(joint, 0.0) > 1.0, "%s turned %f degrees" % [joint, largest.get(joint, 0.0)]
		)
	assert_true(onsets.pianist.size() >= 3, "%d onsets in 2 s of clicks" % onsets.pianist.size())
	# The two may stand a frame apart when the time runs out: the last onset may be one's only.
	var shared := mini(onsets.pianist.size(), onsets.singer.size())
	assert_true(absi(onsets.pianist.size() - onsets.singer.size()) <= 1, "%s" % onsets)
	assert_eq(onsets.singer.slice(0, shared), onsets.pianist.slice(0, shared))


func test_the_overlay_flashes_on_the_beat_and_meters_the_loudness() -> void:
	var overlay: CanvasLayer = Overlay.new()
	add_child(overlay)
	overlay.setup(_stage.modifier, "normal")
	assert_eq(overlay.flash, 0.0, "dark until a beat")
	_stage.modifier.beat.emit(1, 0.5)
	assert_almost_eq(overlay.flash, 0.7, 1e-6, "a beat lights it by its accent")
	overlay._process(0.1)
	assert_almost_eq(overlay.flash, 0.3, 1e-6, "and it fades on the frame clock")
	_stage.modifier.beat.emit(2, 0.0)
	assert_almost_eq(overlay.flash, 0.4, 1e-6, "an unaccented beat still shows")
	# The click track plays (a click each half second): the meter reads the loudness the modifier
	# hears, and fills on the clicks. Headless frames come faster than the music: a second of it.
	var floor_db: float = Overlay.DesignerPanel.LOUDNESS_FLOOR_DB
	var fullest := 0.0
	var frames := 0
	while _stage.music.get_playback_position() < 1.2 and frames < 5000:
		await wait_frames(1)
		frames += 1
		overlay._process(0.0)
		var loudness: float = _stage.modifier.features.loudness
		var expected := clampf(inverse_lerp(floor_db, 0.0, loudness), 0.0, 1.0)
		assert_almost_eq(overlay.level, expected, 1e-6, "the meter's fill at %f dB" % loudness)
		fullest = maxf(fullest, overlay.level)
	assert_true(fullest > 0.3, "the clicks fill the meter: %f" % fullest)
	var label: Label = overlay.find_children("*", "Label", false, false)[0]
	assert_eq(label.text, "normal", "the preset's name")
	overlay.free()


func _preset_index(title: String) -> int:
	var picker: OptionButton = _stage.panel.preset_picker
	for i in picker.item_count:
		if picker.get_item_text(i) == title:
			return i
	return -1


func _bone_origin(bone: String) -> Vector3:
	var skeleton: Skeleton3D = _stage.skeleton
	return skeleton.get_bone_global_pose(skeleton.find_bone(bone)).origin


func _press(key: Key, pressed: bool) -> void:
	var event := InputEventKey.new()
	event.physical_keycode = key
	event.keycode = key
	event.pressed = pressed
	Input.parse_input_event(event)
	Input.flush_buffered_events()
