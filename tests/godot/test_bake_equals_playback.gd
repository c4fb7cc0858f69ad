extends "modifier_test_case.gd"
## A bake of a stream is its live playback: the modifier playing the click track through an
## AudioStreamPlayer, with the shipped model, frame by frame at 30, 60 and 144 fps, against the keys
## of bake_animation(stream, fps). Both go through the one PerformanceStepper; each live frame hears
## the music at that frame's own time, n / fps s (the player is seeked there just before the
## modifier runs, with the audio server held so that no mix lands in between), and the frames come
## at the game's pace. What could still differ is the learned part's timing: the model on its
## worker live, in step in the bake, the same whenever the worker is not late (a stream's frames go
## to it 32 frames ahead). Measured: 0 deg and 0 m apart at every frame at all three rates (the
## quaternions equal); the tolerances leave room for a prediction a loaded machine makes late.

const RATES := [30, 60, 144]
const PLAYED_SECONDS := 4.0
const TOLERANCE_DEGREES := 0.05
const TOLERANCE_METRES := 5e-5
## The heard position is put this far past the frame's time: more than a sample (23 us), so the
## seek's rounding down to a sample never puts it before.
const PAST := 30e-6


## Seeks `player` so that the modifier after it hears `at` plus PAST (MusicGestureModifier3D's
## heard position: the playback position, plus the time since the last mix, minus the latency).
class Cue:
	extends SkeletonModifier3D
	var player: AudioStreamPlayer
	var at := 0.0

	func _process_modification_with_delta(_delta: float) -> void:
		var since := AudioServer.get_time_since_last_mix() - AudioServer.get_output_latency()
		var position := maxf(0.0, at + PAST - since)
		player.seek(position)
		# The playback reports itself a resampling buffer ahead (128 samples, 2.9 ms): seeked that
		# much earlier, it reports the position asked for.
		var ahead := player.get_playback_position() - position
		if position > ahead:
			player.seek(position - ahead)


func _model() -> GestureModel:
	return load("res://addons/cadenza/models/default.onnx")


func test_a_bake_of_a_stream_is_its_live_playback_at_30_60_and_144_fps() -> void:
	for fps in RATES:
		var baker := _rigged()
		baker.model = _model()
		var baked: Animation = baker.bake_animation(_clicks, fps)
		assert_not_null(baked)
		var apart: Dictionary = await _played_against(baked, fps)
		print(
			(
				"bake vs live playback at %d fps: %.6f deg, %.7f m apart at worst over %d frames"
				% [fps, apart.degrees, apart.metres, apart.frames]
			)
		)
		assert_eq(apart.frames, int(PLAYED_SECONDS * fps) + 1, "a pose every frame at %d fps" % fps)
		assert_true(apart.degrees <= TOLERANCE_DEGREES, "%f deg at %d fps" % [apart.degrees, fps])
		assert_true(apart.metres <= TOLERANCE_METRES, "%.7f m at %d fps" % [apart.metres, fps])
		assert_true(apart.motion > 1.0, "the keys compared move (%.1f deg)" % apart.motion)


## Plays the clicks live, frame n heard at n / fps s, and compares each frame's pose with key n.
func _played_against(baked: Animation, fps: int) -> Dictionary:
	var skeleton := _humanoid()
	skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	skeleton.add_child(player)
	var cue := Cue.new()
	cue.player = player
	skeleton.add_child(cue)  # before the modifier: modifiers run in child order
	var modifier := MusicGestureModifier3D.new()
	modifier.model = _model()
	skeleton.add_child(modifier)
	add_child_autofree(skeleton)
	modifier.source = modifier.get_path_to(player)

	var tracks := {}  # bone -> [rotation track, position track]
	for t in baked.get_track_count():
		var bone := skeleton.find_bone(str(baked.track_get_path(t)).get_slice(":", 1))
		if not tracks.has(bone):
			tracks[bone] = [-1, -1]
		tracks[bone][0 if baked.track_get_type(t) == Animation.TYPE_ROTATION_3D else 1] = t
	var poses: Array[Dictionary] = []
	var latest := [{}]  # the frame's modified pose; the skeleton signals none when the pose is its rest
	var read_pose := func() -> Dictionary:
		var pose := {}
		for bone in tracks:
			pose[bone] = [
				skeleton.get_bone_pose_rotation(bone), skeleton.get_bone_pose_position(bone)
			]
		return pose
	skeleton.skeleton_updated.connect(func(): latest[0] = read_pose.call())
	# Another character listening to the player makes the stream's analysis, which every modifier
	# of the stream shares: ready before the first frame compared, as a bake's is.
	var listener := _rigged()
	listener.source = listener.get_path_to(player)
	player.play()
	for wait in 20:
		await get_tree().process_frame
		OS.delay_msec(10)
	listener.get_parent().queue_free()
	var result := {"degrees": 0.0, "metres": 0.0, "frames": 0, "motion": 0.0}
	var started := Time.get_ticks_usec()
	for n in int(PLAYED_SECONDS * fps) + 1:
		latest[0] = {}
		await _heard(skeleton, cue, float(n) / fps, fps)
		poses.append(latest[0] if not latest[0].is_empty() else read_pose.call())
		# Frames at the game's pace, as the model's worker meets them in a game.
		OS.delay_usec(maxi(0, started + int((n + 1) * 1e6 / fps) - Time.get_ticks_usec()))
	player.stop()
	result.frames = poses.size()
	var head := skeleton.find_bone("Head")
	var lowest := INF
	var highest := -INF
	for n in poses.size():
		for bone in tracks:
			var rotation_track: int = tracks[bone][0]
			var position_track: int = tracks[bone][1]
			if rotation_track >= 0:
				var key: Quaternion = baked.track_get_key_value(rotation_track, n)
				var live: Quaternion = poses[n][bone][0]
				var d := rad_to_deg(key.angle_to(live))
				result.degrees = maxf(result.degrees, d)
				if bone == head:
					lowest = minf(lowest, key.get_euler().x)
					highest = maxf(highest, key.get_euler().x)
			if position_track >= 0:
				var key_position: Vector3 = baked.track_get_key_value(position_track, n)
				result.metres = maxf(result.metres, key_position.distance_to(poses[n][bone][1]))
	result.motion = rad_to_deg(highest - lowest)
	return result


## One display frame whose modifiers hear `seconds`. At 0 s, no seek can take back the time since
## the last mix: the frame waits for a mix, so that the position heard is within a feature frame.
func _heard(skeleton: Skeleton3D, cue: Cue, seconds: float, fps: int) -> void:
	cue.at = seconds
	var until := Time.get_ticks_msec() + 500
	while (
		seconds == 0.0
		and AudioServer.get_time_since_last_mix() > 0.004
		and Time.get_ticks_msec() < until
	):
		OS.delay_usec(100)
	AudioServer.lock()  # no mix between the cue's seek and the modifier: the audio thread waits
	skeleton.advance(1.0 / fps)  # the skeleton updates at the end of the frame: wait for it
	await get_tree().process_frame
	AudioServer.unlock()
