extends "modifier_test_case.gd"
## MusicGestureModifier3D on a humanoid: baking, the gestures' shape, mixing, models, failure
## behaviour, editing while the music plays.

const Bake := preload("res://addons/cadenza/bake.gd")


func test_bake_gives_a_track_per_mapped_bone_and_the_same_keys_every_time() -> void:
	var modifier := _rigged()
	var first: Animation = modifier.bake_animation(_clicks, 30)
	assert_not_null(first)
	assert_almost_eq(first.length, SECONDS, 1e-3)
	assert_eq(first.get_track_count(), 15, "14 rotation tracks and the hips' position")
	for t in first.get_track_count():
		assert_eq(first.track_get_key_count(t), int(SECONDS * 30) + 1)
	assert_true(_same_keys(modifier.bake_animation(_clicks, 30), first), "the same keys")


func test_a_bake_in_slices_shows_progress_and_bakes_the_same_keys() -> void:
	var modifier := _rigged()
	var whole: Animation = modifier.bake_animation(_clicks, 30)
	var bake: GestureBake = modifier.start_bake(_clicks, 30)
	var progress: Array[float] = [bake.get_progress()]
	while not bake.process(0.2):
		progress.append(bake.get_progress())
		await get_tree().process_frame
	progress.append(bake.get_progress())
	assert_eq(progress[0], 0.0)
	assert_eq(progress[-1], 1.0)
	for k in range(1, progress.size()):
		assert_true(progress[k] >= progress[k - 1], "progress never goes back")
	var between := progress.filter(func(p): return p > 0.0 and p < 1.0)
	assert_true(between.size() >= 3, "slices: %s" % [progress])
	assert_true(bake.is_finished())
	assert_true(_same_keys(bake.get_animation(), whole), "sliced = whole")
	var abandoned: GestureBake = modifier.start_bake(_clicks, 30)
	abandoned.process(0.1)
	assert_null(abandoned.get_animation(), "nothing before it is finished")
	abandoned = null  # dropped halfway: its analysis stops


func test_the_head_nods_on_the_beats_and_rests_between_them() -> void:
	var modifier := _rigged(_only({"head_bob_weight": 1.0}))
	var skeleton := modifier.get_parent() as Skeleton3D
	var angles := _angles(modifier.bake_animation(_clicks, 100), skeleton, "Head")
	var period := 60.0 / BPM
	var beats := 0
	var on_time := 0
	var resting := 0
	var peak := 0.0
	for k in angles.size():
		peak = maxf(peak, angles[k])
	for b in range(int(3.0 / period), int((SECONDS - 0.5) / period)):
		var click := b * period
		# The bottom of the nod, where it stops, is what reads as the beat (issue 13).
		var deepest := 0.0
		var when := 0.0
		for k in range(int((click - period / 2) * 100), int((click + period / 2) * 100)):
			if angles[k] > deepest:
				deepest = angles[k]
				when = k / 100.0
		beats += 1
		on_time += int(absf(when - click) <= 0.040)
		resting += int(angles[int((click + 0.6 * period) * 100)] < 0.1 * peak)
	assert_true(peak > deg_to_rad(1.0), "the head nods (%f rad)" % peak)
	assert_true(
		on_time >= 0.9 * beats, "%d of %d nods within 40 ms of the click" % [on_time, beats]
	)
	assert_true(resting >= 0.9 * beats, "%d of %d at rest between beats" % [resting, beats])


func test_with_every_weight_at_zero_the_bake_is_the_rest_pose() -> void:
	var modifier := _rigged(_only({}))
	var skeleton := modifier.get_parent() as Skeleton3D
	var animation: Animation = modifier.bake_animation(_clicks, 30)
	for t in animation.get_track_count():
		var bone := skeleton.find_bone(str(animation.track_get_path(t)).get_slice(":", 1))
		var rest := skeleton.get_bone_rest(bone)
		for k in range(0, animation.track_get_key_count(t), 37):
			var value = animation.track_get_key_value(t, k)
			if animation.track_get_type(t) == Animation.TYPE_ROTATION_3D:
				var turn: Quaternion = rest.basis.get_rotation_quaternion().inverse() * value
				assert_almost_eq(turn.get_angle(), 0.0, 1e-5)
			else:
				assert_true((value - rest.origin).length() < 1e-6)


func test_expressiveness_scales_the_motion() -> void:
	var modifier := _rigged()
	var skeleton := modifier.get_parent() as Skeleton3D
	var motion := []
	for expressiveness in [0.25, 0.5, 1.0]:
		modifier.expressiveness = expressiveness
		motion.append(_motion(modifier.bake_animation(_clicks, 30), skeleton))
	assert_true(motion[0] * 1.3 < motion[1], str(motion))
	assert_true(motion[1] * 1.3 < motion[2], str(motion))


func test_30_60_and_144_fps_give_the_same_pose_at_common_times() -> void:
	var modifier := _rigged()
	var bakes := {}
	for fps in [30, 60, 144]:
		bakes[fps] = modifier.bake_animation(_clicks, fps)
	var worst := 0.0
	var where := ""
	for sixth in range(0, int(SECONDS * 6)):
		for t in bakes[30].get_track_count():
			if bakes[30].track_get_type(t) != Animation.TYPE_ROTATION_3D:
				continue
			var reference: Quaternion = bakes[30].track_get_key_value(t, sixth * 5)
			for fps in [60, 144]:
				var other: Quaternion = bakes[fps].track_get_key_value(t, sixth * fps / 6)
				# Component differences: get_angle() of a near-identity float quaternion is noise.
				var d := minf((reference - other).length(), (reference + other).length())
				if d > worst:
					where = (
						"at %.3f s, %s, %d fps" % [sixth / 6.0, bakes[30].track_get_path(t), fps]
					)
				worst = maxf(worst, d)
	assert_true(worst < 1e-5, "largest difference %f %s" % [worst, where])


## The same humanoid with every bone's rest axes turned (Blender-style rigs point Y along the
## bone, others differ): joint positions unchanged, bone frames different.
func _rig_with_other_rest_axes() -> Skeleton3D:
	var plain := _humanoid()
	var rig := Skeleton3D.new()
	var rng := RandomNumberGenerator.new()
	rng.seed = 3
	var globals: Array[Transform3D] = []
	for b in plain.get_bone_count():
		rig.add_bone(plain.get_bone_name(b))
		var axis := Vector3(rng.randf_range(-1, 1), rng.randf_range(-1, 1), 1).normalized()
		var turned := Basis(axis, rng.randf_range(-2.5, 2.5))
		globals.append(Transform3D(turned, plain.get_bone_global_rest(b).origin))
		var parent := plain.get_bone_parent(b)
		rig.set_bone_parent(b, parent)
		var local := globals[b] if parent < 0 else globals[parent].affine_inverse() * globals[b]
		rig.set_bone_rest(b, local)
	rig.reset_bone_poses()
	plain.free()
	return rig


## Skeleton-space rotation of `bone` from its rest, with the animation's keys at `key` applied.
func _world_motion(skeleton: Skeleton3D, animation: Animation, key: int, bone: String) -> Basis:
	skeleton.reset_bone_poses()
	for t in animation.get_track_count():
		if animation.track_get_type(t) == Animation.TYPE_ROTATION_3D:
			var b := skeleton.find_bone(str(animation.track_get_path(t)).get_slice(":", 1))
			skeleton.set_bone_pose_rotation(b, animation.track_get_key_value(t, key))
	var b := skeleton.find_bone(bone)
	return skeleton.get_bone_global_pose(b).basis * skeleton.get_bone_global_rest(b).basis.inverse()


func test_rigs_with_other_rest_axes_move_the_same_in_skeleton_space() -> void:
	var plain := _humanoid()
	var rig := _rig_with_other_rest_axes()
	var animations := []
	for skeleton in [plain, rig]:
		var modifier := MusicGestureModifier3D.new()
		modifier.profile = GestureProfile.preset("exaggerated")
		skeleton.add_child(modifier)
		add_child_autofree(skeleton)
		animations.append(modifier.bake_animation(_clicks, 10))
	var worst := 0.0
	var moved := 0.0
	for key in range(0, int(SECONDS * 10), 3):
		for bone in ["Head", "LeftHand", "UpperChest"]:
			var a := _world_motion(plain, animations[0], key, bone)
			var b := _world_motion(rig, animations[1], key, bone)
			var qa := a.get_rotation_quaternion()
			var qb := b.get_rotation_quaternion()
			worst = maxf(worst, minf((qa - qb).length(), (qa + qb).length()))
			moved = maxf(moved, a.get_rotation_quaternion().get_angle())
	assert_true(moved > deg_to_rad(2.0), "the head moves (%f rad)" % moved)
	assert_true(worst < 1e-4, "largest difference between the rigs %f" % worst)


func test_without_weights_or_with_influence_zero_the_base_pose_stays() -> void:
	var modifier := _rigged(_only({}))
	var skeleton := modifier.get_parent() as Skeleton3D
	skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	var head := skeleton.find_bone("Head")
	var base := Quaternion(Vector3.UP, 0.4)
	var seen: Array[Quaternion] = []
	skeleton.skeleton_updated.connect(func(): seen.append(skeleton.get_bone_pose_rotation(head)))
	for i in 5:
		skeleton.set_bone_pose_rotation(head, base)  # what an AnimationPlayer would set
		skeleton.advance(0.05)
		await wait_frames(1)
	modifier.profile = GestureProfile.preset("exaggerated")
	modifier.influence = 0.0
	for i in 5:
		skeleton.set_bone_pose_rotation(head, base)
		skeleton.advance(0.05)
		await wait_frames(1)
	assert_true(seen.size() >= 10)
	for rotation in seen:
		assert_almost_eq((base.inverse() * rotation).get_angle(), 0.0, 1e-5)


func test_gesture_weights_read_what_the_gestures_use_as_they_glide() -> void:
	var profile: Resource = GestureProfile.new()
	profile.head_bob_weight = 0.3
	profile.mix_learned = 0.5
	var modifier := _rigged(profile)
	modifier.expressiveness = 0.5
	modifier.reset()  # the next frame starts at the settings
	await get_tree().process_frame
	await get_tree().process_frame
	var weights: Dictionary = modifier.get_gesture_weights()
	assert_almost_eq(weights["head_bob_weight"], 0.3, 1e-6, "a performance starts at its settings")
	assert_almost_eq(weights["mix_learned"], 0.5, 1e-6)
	assert_almost_eq(weights["mix_expressiveness"], 0.5, 1e-6, "the character's expressiveness")
	assert_false(weights.has("mix_response_seconds"), "only shares, masks and weights")
	assert_true(weights.has("sway_weight") and weights.has("mix_left_arm"))
	profile.head_bob_weight = 1.0
	await get_tree().process_frame
	await get_tree().process_frame
	var gliding: float = modifier.get_gesture_weights()["head_bob_weight"]
	assert_true(gliding > 0.3 and gliding < 0.95, "on its way: %f" % gliding)
	# Two seconds of game time, stepped: the glide follows the frames' delta, not the clock.
	await step_skeletons([modifier.get_parent()], 2.0)
	assert_almost_eq(modifier.get_gesture_weights()["head_bob_weight"], 1.0, 1e-3)
	assert_eq(modifier.features, modifier.get_features())


func test_a_crowd_frame_asks_its_player_once_and_looks_nothing_up() -> void:
	# Counted, not timed: a frame of 1, 10 or 100 characters on one player (half with the model)
	# makes the same calls into the scene and the registries, none, and asks the player once.
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	add_child_autofree(player)
	player.play()
	for count in [1, 10, 100]:
		var skeletons: Array[Skeleton3D] = []
		for i in count:
			var modifier := _rigged()
			modifier.model = _model() if i % 2 == 0 else null
			modifier.source = modifier.get_path_to(player)
			skeletons.append(modifier.get_parent())
		await wait_frames(3)  # sources looked up, the analysis and the model's batch joined
		var before: Dictionary = MusicGestureModifier3D.get_frame_counters()
		const FRAMES := 10
		await wait_frames(FRAMES)
		var after: Dictionary = MusicGestureModifier3D.get_frame_counters()
		assert_eq(after.scene - before.scene, 0, "scene look-ups of %d characters" % count)
		assert_eq(after.registry - before.registry, 0, "registry look-ups of %d" % count)
		assert_eq(
			after.player_queries - before.player_queries,
			FRAMES,
			"the player asked once a frame for %d characters" % count
		)
		for skeleton in skeletons:
			skeleton.free()
	# And the source is looked up again when it may lead elsewhere: set anew, or its player gone.
	var modifier := _rigged()
	modifier.source = modifier.get_path_to(player)
	await wait_frames(2)
	var counted: int = MusicGestureModifier3D.get_frame_counters().scene
	modifier.source = modifier.source
	await wait_frames(2)
	assert_eq(MusicGestureModifier3D.get_frame_counters().scene, counted + 1, "set anew")
	var moved := player.get_parent()
	moved.remove_child(player)
	await wait_frames(1)
	moved.add_child(player)
	await wait_frames(2)
	assert_true(
		MusicGestureModifier3D.get_frame_counters().scene > counted + 1, "its player left the tree"
	)


func _model() -> GestureModel:
	return load("res://addons/cadenza/models/default.onnx")


func test_the_debug_group_shows_state_without_storing_it() -> void:
	var modifier := _rigged()
	var in_debug := {}
	var group := ""
	for property in modifier.get_property_list():
		if property.usage & (PROPERTY_USAGE_GROUP | PROPERTY_USAGE_CATEGORY):
			group = property.name
		elif group == "Debug":
			in_debug[property.name] = property.usage
	assert_eq(in_debug.keys(), ["editor_preview", "features", "gesture_weights"])
	for shown in ["features", "gesture_weights"]:
		assert_ne(in_debug[shown] & PROPERTY_USAGE_READ_ONLY, 0, shown + " is read-only")
		assert_eq(in_debug[shown] & PROPERTY_USAGE_STORAGE, 0, shown + " is not saved")
	assert_true(modifier.editor_preview, "the editor previews by default")


func test_a_source_that_is_not_a_player_is_reported() -> void:
	var modifier := _rigged()
	var skeleton := modifier.get_parent()
	var not_a_player := Node3D.new()
	skeleton.add_child(not_a_player)
	modifier.source = modifier.get_path_to(not_a_player)
	assert_has(
		modifier._get_configuration_warnings(),
		"source must be an AudioStreamPlayer or AudioStreamPlayer3D."
	)
	modifier.source = NodePath("../Nowhere")
	var warnings: PackedStringArray = modifier._get_configuration_warnings()
	assert_true(warnings.size() == 1 and "finds no node" in warnings[0], str(warnings))


func test_bake_refuses_what_it_cannot_bake() -> void:
	var modifier := _rigged()
	expect_engine_error("the stream is missing or has no length")
	assert_null(modifier.bake_animation(null, 30))
	expect_engine_error("fps must be 1 to 1000")
	assert_null(modifier.bake_animation(_clicks, 0))
	var loose := MusicGestureModifier3D.new()
	expect_engine_error("must be a child of a Skeleton3D")
	assert_null(loose.bake_animation(_clicks, 30))
	loose.free()


func test_a_learned_model_joins_the_mix() -> void:
	var modifier := _rigged(_only({}))
	var skeleton := modifier.get_parent() as Skeleton3D
	modifier.model = _test_model("linear.onnx")
	assert_eq(modifier._get_configuration_warnings().size(), 1, "only the missing source")
	var learned := _motion(modifier.bake_animation(_clicks, 30), skeleton)
	modifier.profile.mix_learned = 0.0
	var without := _motion(modifier.bake_animation(_clicks, 30), skeleton)
	assert_true(learned > 0.01, "the model moves the body (%f)" % learned)
	assert_almost_eq(without, 0.0, 1e-6, "mix_learned 0 leaves it out")


func test_a_corrupt_model_is_reported_and_the_gestures_carry_on() -> void:
	var path := "user://cadenza_broken_model.onnx"
	var file := FileAccess.open(path, FileAccess.WRITE)
	file.store_string("this is not an ONNX model")
	file.close()
	var modifier := _rigged()
	var skeleton := modifier.get_parent() as Skeleton3D
	var reference := _motion(modifier.bake_animation(_clicks, 30), skeleton)
	expect_engine_error("the model is not used, procedural gestures carry on")
	modifier.set("model", path)  # as a scene saved with the path reads it
	var warnings := modifier._get_configuration_warnings()
	assert_true(warnings.size() == 2 and "The model is not used" in warnings[0], str(warnings))
	assert_almost_eq(_motion(modifier.bake_animation(_clicks, 30), skeleton), reference, 1e-9)
	DirAccess.remove_absolute(path)


func test_the_shipped_default_model_loads_and_moves_the_body() -> void:
	var modifier := _rigged(_only({}))
	var skeleton := modifier.get_parent() as Skeleton3D
	modifier.model = load("res://addons/cadenza/models/default.onnx")
	assert_eq(modifier._get_configuration_warnings().size(), 1, "only the missing source")
	assert_true(_motion(modifier.bake_animation(_clicks, 30), skeleton) > 0.01)


func test_changes_while_the_music_plays_cause_no_errors() -> void:
	var skeleton := _humanoid()
	add_child_autofree(skeleton)
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	skeleton.add_child(player)
	var first := MusicGestureModifier3D.new()
	var second := MusicGestureModifier3D.new()  # two on one skeleton
	for modifier in [first, second]:
		skeleton.add_child(modifier)
		modifier.source = modifier.get_path_to(player)
	player.play()
	var other := _humanoid()
	add_child_autofree(other)
	for round in 12:
		await get_tree().process_frame
		match round % 6:
			0:
				first.profile = GestureProfile.preset(["still", "rhythmic"][round % 2])
			1:
				second.expressiveness = 0.2 * round
			2:
				first.reparent(other)  # leaves the player's skeleton, keeps its NodePath
			3:
				first.reparent(skeleton)
				player.seek(randf_range(0.0, SECONDS - 1.0))
			4:
				second.model = _test_model("linear.onnx")
			5:
				second.bone_map = null
	var third := MusicGestureModifier3D.new()
	skeleton.add_child(third)
	third.source = third.get_path_to(player)
	await get_tree().process_frame
	third.free()  # freed while its analysis may still be running
	second.free()
	# What is left still works: the first modifier goes on moving its skeleton to the music (one
	# that stopped would leave every bone where it is, to the float).
	first.profile = GestureProfile.preset("rhythmic")
	player.play()  # from the start: the random seeks may have left it at the end
	var poses: Array[Array] = []
	var seen := func():
		var pose := []
		for bone in skeleton.get_bone_count():
			pose.append(skeleton.get_bone_pose_rotation(bone))
		poses.append(pose)
	skeleton.skeleton_updated.connect(seen)
	while player.get_playback_position() < 1.0:  # a second of music: its first beats
		await get_tree().process_frame
	skeleton.skeleton_updated.disconnect(seen)
	player.stop()
	var turned := 0.0
	for i in range(1, poses.size()):
		for bone in poses[i].size():
			turned += (poses[i][bone] as Quaternion).angle_to(poses[i - 1][bone])
	assert_true(turned > 0.01, "the bones turned %f rad over %d poses" % [turned, poses.size()])


func test_bake_to_file_writes_whole_files_and_keeps_existing_ones() -> void:
	var modifier := _rigged()
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	modifier.get_parent().add_child(player)
	modifier.source = modifier.get_path_to(player)
	var path := "user://cadenza_bake_test.tres"
	DirAccess.remove_absolute(path)
	assert_eq(Bake.bake_to_file(modifier, path, 10), OK)
	var baked: Animation = ResourceLoader.load(path, "", ResourceLoader.CACHE_MODE_IGNORE)
	assert_eq(baked.get_track_count(), 15)
	var before := FileAccess.get_file_as_bytes(path)
	expect_engine_error("exists; it was left as it is")
	assert_eq(Bake.bake_to_file(modifier, path, 30), ERR_ALREADY_EXISTS)
	assert_eq(FileAccess.get_file_as_bytes(path), before, "not overwritten unasked")
	assert_eq(Bake.bake_to_file(modifier, path, 30, true), OK)
	assert_ne(FileAccess.get_file_as_bytes(path), before, "overwritten when asked")
	assert_false(FileAccess.file_exists("user://cadenza_bake_test.partial.tres"))
	expect_engine_error("bake to a .res or .tres file")
	assert_eq(Bake.bake_to_file(modifier, "user://dance.anim"), ERR_FILE_BAD_PATH)
	modifier.source = NodePath()
	expect_engine_error("set the modifier's source")
	assert_eq(Bake.bake_to_file(modifier, "user://cadenza_unused.res"), ERR_UNCONFIGURED)
	modifier.source = modifier.get_path_to(player)
	var seen: Array[float] = []
	var stepped := "user://cadenza_bake_test_in_steps.tres"
	assert_eq(await Bake.bake_to_file_in_steps(modifier, stepped, 30, true, seen.append), OK)
	assert_true(seen.size() >= 2 and seen[-1] == 1.0, str(seen))
	assert_true(
		_same_keys(
			ResourceLoader.load(stepped, "", ResourceLoader.CACHE_MODE_IGNORE),
			ResourceLoader.load(path, "", ResourceLoader.CACHE_MODE_IGNORE)
		),
		"in steps = at once"
	)
	for file in [path, stepped]:
		DirAccess.remove_absolute(file)


func test_a_scene_saved_with_the_model_as_a_path_loads_it_and_saves_it_as_a_resource() -> void:
	# As scenes were saved before `model` was a GestureModel resource.
	var fixture := ProjectSettings.globalize_path("res://").path_join(
		"../tests/godot_fixtures/scenes/model_as_path.tscn"
	)
	var scene: Node = (load(fixture) as PackedScene).instantiate()
	add_child_autofree(scene)
	var modifier: MusicGestureModifier3D = scene.get_node("Gestures")
	assert_true(modifier.model is GestureModel, "the path was read as a GestureModel")
	assert_eq(modifier.model.resource_path, "res://addons/cadenza/models/default.onnx")
	assert_eq(modifier.model.frame_rate, 100)
	for warning in modifier._get_configuration_warnings():
		assert_false("model" in warning, warning)
	var packed := PackedScene.new()
	assert_eq(packed.pack(scene), OK)
	var saved := "user://cadenza_model_as_resource.tscn"
	assert_eq(ResourceSaver.save(packed, saved), OK)
	var text := FileAccess.get_file_as_string(saved)
	DirAccess.remove_absolute(saved)
	assert_true(
		'[ext_resource type="GestureModel" path="res://addons/cadenza/models/default.onnx"' in text,
		text
	)
	assert_false('model = "res://' in text, text)


func test_the_loader_refuses_a_broken_model_file_as_godot_does() -> void:
	var path := "user://cadenza_not_a_model.onnx"
	var file := FileAccess.open(path, FileAccess.WRITE)
	file.store_string("this is not an ONNX model")
	file.close()
	expect_engine_error(
		"GestureModel: 'user://cadenza_not_a_model.onnx' not a model onnxruntime can run"
	)
	expect_engine_error("loading resource: ")  # Godot's own two lines: "Error ..." and "Failed ..."
	var loaded = ResourceLoader.load(path, "GestureModel", ResourceLoader.CACHE_MODE_IGNORE)
	assert_null(loaded)
	DirAccess.remove_absolute(path)
	assert_has(ResourceLoader.get_recognized_extensions_for_type("GestureModel"), "onnx")


## `wav` (16-bit) with every sample scaled by `gain`: the same music, quieter.
func _scaled(wav: AudioStreamWAV, gain: float) -> AudioStreamWAV:
	var data := wav.data.duplicate()
	for i in range(0, data.size(), 2):
		data.encode_s16(i, clampi(roundi(data.decode_s16(i) * gain), -32768, 32767))
	var scaled := wav.duplicate() as AudioStreamWAV
	scaled.data = data
	return scaled


## The clicks with a melody over them (0.2 full scale, a note every 0.4 s), swelling and fading over
## 8 s phrases: music with dynamics (a steady level is not lifted, as a noise floor is not), whose
## loud passages reach about -15 dBFS, so that 25 dB lower it is still above the feature analysis's
## own gates (beats in an envelope under -60 dBFS are not music: audio_analyzer.cpp).
func _band(seconds: float) -> AudioStreamWAV:
	var wav := ClickTrack.make(BPM, seconds)
	var data := wav.data.duplicate()
	var notes := [60, 64, 67, 72, 67, 64, 62, 65, 69, 74, 69, 65]
	var phase := 0.0
	for i in range(data.size() / 2):
		var t := float(i) / wav.mix_rate
		var note: int = notes[int(t / 0.4) % notes.size()]
		phase += 440.0 * pow(2.0, (note - 69) / 12.0) / wav.mix_rate
		var swell := 0.55 + 0.45 * sin(TAU * t / 8.0)
		var sample := swell * (data.decode_s16(i * 2) + 0.2 * sin(TAU * phase) * 32767.0)
		data.encode_s16(i * 2, clampi(roundi(sample), -32768, 32767))
	wav.data = data
	return wav


func test_level_invariance_the_same_music_25_db_lower_moves_alike() -> void:
	# Relative dynamics (the default) follows the performance's own range: a quiet input moves as a
	# loud one. Absolute dBFS (dynamics_relative 0), what the test tells it from, barely moves at
	# -25 dB.
	var loud := _band(20.0)
	var quiet := _scaled(loud, pow(10.0, -25.0 / 20.0))
	var motion := {}
	for relative in [1.0, 0.0]:
		var profile := GestureProfile.new()
		profile.dynamics_relative = relative
		var modifier := _rigged(profile)
		var skeleton := modifier.get_parent() as Skeleton3D
		motion[relative] = [
			_motion(modifier.bake_animation(loud, 30), skeleton),
			_motion(modifier.bake_animation(quiet, 30), skeleton)
		]
	var relative: Array = motion[1.0]
	var absolute: Array = motion[0.0]
	assert_true(relative[0] > 0.1, str(motion))
	assert_true(absf(relative[1] / relative[0] - 1.0) < 0.2, "relative within 20 %: " + str(motion))
	assert_true(absolute[1] < 0.5 * absolute[0], "absolute much smaller: " + str(motion))


func test_a_source_player_without_a_stream_is_warned_about_until_it_has_one() -> void:
	var modifier := _rigged()
	var player := AudioStreamPlayer.new()
	modifier.get_parent().add_child(player)
	modifier.source = modifier.get_path_to(player)
	var warnings := modifier._get_configuration_warnings()
	assert_eq(warnings.size(), 1, str(warnings))
	assert_true("has no stream" in warnings[0], str(warnings))
	player.stream = _clicks
	assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
