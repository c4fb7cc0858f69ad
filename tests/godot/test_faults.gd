extends "modifier_test_case.gd"
## Faults a game meets, injected: a model file changed while loaded, a model that breaks down for
## some characters of a batch, streams of unusual rates and channel counts, a bus renamed while
## listened to. Each must give a clear message, leave the rest working and never put a
## non-finite value on a bone.

const CHANGING_MODEL := "user://cadenza_changing_model.onnx"


func _write(path: String, bytes: PackedByteArray) -> void:
	var file := FileAccess.open(path, FileAccess.WRITE)
	file.store_buffer(bytes)
	file.close()


func test_a_model_file_rewritten_cut_short_or_deleted_while_loaded_changes_nothing() -> void:
	var linear := FileAccess.get_file_as_bytes(_test_model_path("linear.onnx"))
	_write(CHANGING_MODEL, linear)
	var modifier := _rigged(_only({}))  # learned gestures only
	var skeleton := modifier.get_parent() as Skeleton3D
	modifier.set("model", CHANGING_MODEL)
	var other := _rigged(_only({}))
	other.set("model", CHANGING_MODEL)
	var loaded: Animation = modifier.bake_animation(_clicks, 30)
	assert_true(_motion(loaded, skeleton) > 0.01, "the model moves the body")
	var changes := {
		"rewritten with another model":
		FileAccess.get_file_as_bytes(_test_model_path("poisoned.onnx")),
		"cut short": linear.slice(0, linear.size() / 2),
	}
	for change in changes:
		_write(CHANGING_MODEL, changes[change])
		assert_true(_same_keys(modifier.bake_animation(_clicks, 30), loaded), change)
	DirAccess.remove_absolute(CHANGING_MODEL)
	assert_true(_same_keys(modifier.bake_animation(_clicks, 30), loaded), "deleted")
	assert_eq(modifier._get_configuration_warnings().size(), 1, "only the missing source")

	# Set again, the file is read again: gone, it is refused once and the gestures go on without it.
	expect_engine_error("the model is not used, procedural gestures carry on: cannot read")
	modifier.set("model", CHANGING_MODEL)
	var warnings := modifier._get_configuration_warnings()
	assert_true(warnings.size() == 2 and "cannot read" in warnings[0], str(warnings))
	assert_almost_eq(_motion(modifier.bake_animation(_clicks, 30), skeleton), 0.0, 1e-9)
	assert_true(_same_keys(other.bake_animation(_clicks, 30), loaded), "the other keeps its model")
	_write(CHANGING_MODEL, linear.slice(0, linear.size() / 2))
	expect_engine_error("not a model onnxruntime can run")
	modifier.set("model", CHANGING_MODEL)
	assert_true("not a model onnxruntime can run" in modifier._get_configuration_warnings()[0])
	_write(CHANGING_MODEL, linear)
	modifier.set("model", CHANGING_MODEL)
	assert_eq(modifier._get_configuration_warnings().size(), 1, "whole again, it is used")
	assert_true(_same_keys(modifier.bake_animation(_clicks, 30), loaded))
	DirAccess.remove_absolute(CHANGING_MODEL)


## `count` characters on one skeleton each, each playing its own stream, all with `model`.
func _performers(streams: Array, model: GestureModel) -> Array[MusicGestureModifier3D]:
	var modifiers: Array[MusicGestureModifier3D] = []
	for stream in streams:
		var modifier := _rigged(_only({"mix_learned": 1.0}))
		var player := AudioStreamPlayer.new()
		player.stream = stream
		modifier.get_parent().add_child(player)
		modifier.source = modifier.get_path_to(player)
		modifier.model = model
		modifiers.append(modifier)
	return modifiers


## The largest turn of any bone from its rest, in radians. From the turn's vector part, not
## Quaternion.angle_to: its arc cosine of a float dot product reads every turn under about 7e-4 rad
## as 0 or 7e-4, and the learned turns measured here are that small.
func _turn(skeleton: Skeleton3D) -> float:
	var largest := 0.0
	for bone in skeleton.get_bone_count():
		var rest := skeleton.get_bone_rest(bone).basis.get_rotation_quaternion()
		var turn := rest.inverse() * skeleton.get_bone_pose_rotation(bone)
		var half_sine := Vector3(turn.x, turn.y, turn.z).length()
		largest = maxf(largest, 2.0 * asin(minf(1.0, half_sine)))
	return largest


## What `skeleton` does from now on, as its modifiers leave it each frame (the modified pose is
## there only while skeleton_updated is emitted): the least and largest turn of any bone from its
## rest, and whether any bone ever held a value that is not finite.
func _watch(skeleton: Skeleton3D) -> Dictionary:
	var record := {"least": INF, "turn": 0.0, "finite": true}
	skeleton.skeleton_updated.connect(
		func():
			for bone in skeleton.get_bone_count():
				var rotation := skeleton.get_bone_pose_rotation(bone)
				var position := skeleton.get_bone_pose_position(bone)
				if not (rotation.is_finite() and position.is_finite()):
					record.finite = false
			var turn := _turn(skeleton)
			record.least = minf(record.least, turn)
			record.turn = maxf(record.turn, turn)
	)
	return record


## Plays every modifier's player for `seconds`; what each skeleton did meanwhile (_watch).
func _perform(modifiers: Array[MusicGestureModifier3D], seconds: float) -> Array[Dictionary]:
	var seen: Array[Dictionary] = []
	for modifier in modifiers:
		seen.append(_watch(modifier.get_parent()))
		modifier.get_node(modifier.source).play()
	await get_tree().create_timer(seconds).timeout
	for modifier in modifiers:
		modifier.get_node(modifier.source).stop()
	return seen


func test_a_model_that_breaks_down_for_some_characters_leaves_the_others_alone() -> void:
	var quiet := ClickTrack.make(BPM, SECONDS, 7, 0.03)  # rms under the models' 0.05
	for model in ["loud_nan.onnx", "loud_huge.onnx"]:
		# One loud character between two quiet ones, all in one batch of the model, and a quiet
		# one with linear.onnx (which computes the same for quiet rows) in a batch of its own.
		var modifiers := _performers([quiet, _clicks, quiet], _test_model(model))
		modifiers.append_array(_performers([quiet], _test_model("linear.onnx")))
		expect_engine_error("the model failed, procedural gestures carry on")
		var seen := await _perform(modifiers, 2.0)
		for k in modifiers.size():
			assert_true(seen[k].finite, "%s: character %d's bones stay finite" % [model, k])
		var loud := modifiers[1]._get_configuration_warnings()
		assert_true(
			(
				loud.size() == 1
				and (
					"the model predicted a value that is not a finite number within its bounds"
					in loud[0]
				)
			),
			"%s: %s" % [model, loud]
		)
		var alone: float = seen[3].turn
		assert_true(
			alone > 1e-4, "%s: the learned gestures move the body (%f rad)" % [model, alone]
		)
		# Live, how far a character turns depends on frame timing (the learned state integrates
		# every frame it is given), so the quiet ones are held to the size of the one alone, not to
		# its numbers; a reset of theirs would be reported as a failure.
		for k in [0, 2]:
			assert_eq(modifiers[k]._get_configuration_warnings(), PackedStringArray(), model)
			assert_true(
				seen[k].turn > 0.2 * alone and seen[k].turn < 5.0 * alone,
				"%s: quiet %d turns %f rad, alone %f" % [model, k, seen[k].turn, alone]
			)
		for modifier in modifiers:
			modifier.get_parent().free()


func test_streams_of_8_to_192_khz_mono_and_stereo_give_the_same_gestures() -> void:
	var modifier := _rigged(_only({"head_bob_weight": 1.0}))
	var skeleton := modifier.get_parent() as Skeleton3D
	var seconds := 4.0
	var reference := _motion(modifier.bake_animation(ClickTrack.make(BPM, seconds), 30), skeleton)
	assert_true(reference > 0.05, "the head nods at 44.1 kHz (%f)" % reference)
	for rate in [8000, 11025, 22050, 48000, 96000, 192000]:
		for stereo in [false, true]:
			var stream := ClickTrack.make(BPM, seconds, 7, 0.6, rate, stereo)
			var animation: Animation = modifier.bake_animation(stream, 30)
			var what := "%d Hz %s" % [rate, "stereo" if stereo else "mono"]
			assert_almost_eq(animation.length, seconds, 1e-3, what)
			var motion := _motion(animation, skeleton)
			assert_true(
				motion > 0.7 * reference and motion < 1.4 * reference,
				"%s: motion %f, at 44.1 kHz %f" % [what, motion, reference]
			)


## A WAV file of `channels` channels of a 440 Hz tone, 16 bits.
func _wav_file(channels: int, rate: int, seconds: float) -> PackedByteArray:
	var frames := int(seconds * rate)
	var data := PackedByteArray()
	data.resize(frames * channels * 2)
	for i in frames:
		var sample := int(16000.0 * sin(TAU * 440.0 * i / rate))
		for c in channels:
			data.encode_s16((i * channels + c) * 2, sample)
	var head := PackedByteArray()
	head.resize(44)
	head.encode_u32(0, 0x46464952)  # "RIFF"
	head.encode_u32(4, 36 + data.size())
	head.encode_u32(8, 0x45564157)  # "WAVE"
	head.encode_u32(12, 0x20746d66)  # "fmt "
	head.encode_u32(16, 16)
	head.encode_u16(20, 1)  # PCM
	head.encode_u16(22, channels)
	head.encode_u32(24, rate)
	head.encode_u32(28, rate * channels * 2)
	head.encode_u16(32, channels * 2)
	head.encode_u16(34, 16)
	head.encode_u32(36, 0x61746164)  # "data"
	head.encode_u32(40, data.size())
	return head + data


## Godot's AudioStreamWAV holds mono or stereo only: a file of more channels is refused when it is
## loaded, with Godot's own message, and never reaches a modifier. (The command line reads any
## channel count itself: tests/python/test_faults.py.)
func test_wav_files_of_1_2_6_and_8_channels_are_analysed_or_refused_by_godot() -> void:
	var modifier := _rigged()
	for channels in [1, 2, 6, 8]:
		for rate in [8000, 192000]:
			var what := "%d channels at %d Hz" % [channels, rate]
			if channels > 2:
				expect_engine_error("Format not supported for WAVE file (not stereo or mono)")
			var stream := AudioStreamWAV.load_from_buffer(_wav_file(channels, rate, 1.0))
			if channels > 2:
				assert_null(stream, what)
				continue
			var animation: Animation = modifier.bake_animation(stream, 30)
			assert_almost_eq(animation.length, 1.0, 1e-3, what)
			assert_eq(animation.track_get_key_count(0), 31, what)


func test_a_bus_renamed_while_listened_to_is_let_go_and_taken_again() -> void:
	AudioServer.add_bus()
	var bus := AudioServer.bus_count - 1
	AudioServer.set_bus_name(bus, "CadenzaRenamed")
	var modifier := _rigged()
	modifier.bus = "CadenzaRenamed"
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	player.bus = "CadenzaRenamed"
	add_child_autofree(player)
	player.play()
	await wait_frames(5)
	assert_eq(AudioServer.get_bus_effect_count(bus), 1, "listened to")

	# Renamed: the modifier names a bus that is not there any more; it lets the renamed one go.
	AudioServer.set_bus_name(bus, "CadenzaElsewhere")
	var follower := _rigged()  # listens to the bus under its new name
	follower.bus = "CadenzaElsewhere"
	expect_engine_error(
		"cannot listen to bus 'CadenzaRenamed': there is no audio bus 'CadenzaRenamed'"
	)
	await wait_frames(5)
	assert_eq(
		modifier._get_configuration_warnings(),
		PackedStringArray(
			["Live audio is not listened to: there is no audio bus 'CadenzaRenamed'."]
		)
	)
	assert_eq(AudioServer.get_bus_effect_count(bus), 1, "the follower's capture only")
	assert_eq(follower._get_configuration_warnings(), PackedStringArray())
	var seen := _watch(modifier.get_parent())
	await step_skeletons([modifier.get_parent()], 0.5)
	assert_true(seen.finite and seen.turn > seen.least, "it breathes on: %s" % [seen])

	# Named so again: listened to again (the follower names the gone bus now), one capture for both.
	expect_engine_error("cannot listen to bus 'CadenzaElsewhere'")
	AudioServer.set_bus_name(bus, "CadenzaRenamed")
	await wait_frames(5)
	assert_eq(modifier._get_configuration_warnings(), PackedStringArray())
	follower.bus = "CadenzaRenamed"
	# Two seconds of the clicks as the audio server plays them, read every frame: a click's level
	# lasts a few feature frames, which reads ten times a second can miss.
	var loudest := [0.0, 0.0]
	var until := Time.get_ticks_msec() + 2000
	while Time.get_ticks_msec() < until:
		await get_tree().process_frame
		loudest[0] = maxf(loudest[0], modifier.get_features()["rms"])
		loudest[1] = maxf(loudest[1], follower.get_features()["rms"])
	assert_eq(AudioServer.get_bus_effect_count(bus), 1, "one capture, shared again")
	assert_true(loudest[0] > 0.05 and loudest[1] > 0.05, "both hear the clicks: rms %s" % [loudest])
	player.stop()
	modifier.get_parent().free()
	follower.get_parent().free()
	assert_eq(AudioServer.get_bus_effect_count(bus), 0, "the capture leaves with its listeners")
	AudioServer.remove_bus(bus)
