extends "modifier_test_case.gd"
## A bake of a stream is its live playback: the modifier playing the click track through an
## AudioStreamPlayer, with the shipped model, frame by frame at 30, 60 and 144 fps, against the keys
## of bake_animation(stream, fps). Both go through the one PerformanceStepper; each live frame hears
## the music at that frame's own time, n / fps s (the player is seeked there just before the
## modifier runs, with the audio server held so that no mix lands in between), and the frames come
## at the game's pace. What could still differ is the learned part's timing: the model on its
## worker live, in step in the bake, the same whenever the worker is not late (a stream's frames go
## to it 32 frames ahead). Measured: 0 deg and 0 m apart at every frame at all three rates (the
## quaternions equal). A machine too busy for the model's thread makes a prediction late now and
## then (the modifier counts them): such a playback is played again, up to ATTEMPTS times, and
## only one with none late is compared.
##
## A crowd is the same: each of its performers (different profiles, rigs and models) moves live as
## its own bake, so a performer in a crowd moves as it does alone, whatever the crowd shares.

const RATES := [30, 60, 144]
const PLAYED_SECONDS := 4.0
const TOLERANCE_DEGREES := 0.05
const TOLERANCE_METRES := 5e-5
const ATTEMPTS := 3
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
		var apart: Dictionary = {}
		for attempt in ATTEMPTS:
			apart = await _played_against(baked, fps)
			if apart.late == 0:
				break
			print("at %d fps %d predictions came late: played again" % [fps, apart.late])
		assert_eq(apart.late, 0, "a playback at %d fps with no prediction late" % fps)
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


func test_each_of_a_crowd_moves_as_its_own_bake() -> void:
	const FPS := 60
	const CROWD := 60  # listeners beside the four compared, all on the one player
	var performers: Array[MusicGestureModifier3D] = []
	for setup in [
		["normal", true, 1.75, false],
		["exaggerated", false, 1.75, false],
		["rhythmic", true, 1.5, true],
		["still", false, 1.9, true],
	]:
		var skeleton := _humanoid_of(setup[2], setup[3])
		var modifier := MusicGestureModifier3D.new()
		modifier.profile = GestureProfile.preset(setup[0])
		modifier.model = _model() if setup[1] else null
		if setup[3]:
			modifier.bone_map = _renamed_bone_map()
		skeleton.add_child(modifier)
		performers.append(modifier)
	var bakes: Array[Animation] = []
	for performer in performers:
		var baker: MusicGestureModifier3D = performer.duplicate()
		var rig: Skeleton3D = performer.get_parent().duplicate()
		for child in rig.get_children():
			rig.remove_child(child)
			child.free()
		rig.add_child(baker)
		add_child_autofree(rig)
		bakes.append(baker.bake_animation(_clicks, FPS))
		assert_not_null(bakes[-1])
	var others: Array[MusicGestureModifier3D] = []
	for i in CROWD:
		var listener := MusicGestureModifier3D.new()
		listener.model = _model() if i % 2 == 0 else null
		var skeleton := _humanoid()
		skeleton.add_child(listener)
		others.append(listener)
	var results: Array[Dictionary] = []
	for attempt in ATTEMPTS:
		results = await _crowd_played_against(performers + others, bakes, FPS)
		if results.all(func(apart: Dictionary) -> bool: return apart.late == 0):
			break
		print("predictions came late in the crowd: played again")
	for k in bakes.size():
		var apart: Dictionary = results[k]
		print(
			(
				"performer %d of a crowd of %d vs its bake: %.6f deg, %.7f m apart at worst"
				% [k, performers.size() + CROWD, apart.degrees, apart.metres]
			)
		)
		assert_eq(apart.late, 0, "performer %d: no prediction late" % k)
		assert_eq(apart.frames, int(PLAYED_SECONDS * FPS) + 1, "a pose every frame")
		assert_true(apart.degrees <= TOLERANCE_DEGREES, "performer %d: %f deg" % [k, apart.degrees])
		assert_true(apart.metres <= TOLERANCE_METRES, "performer %d: %.7f m" % [k, apart.metres])
		assert_true(apart.motion > 0.5, "performer %d moves (%.1f deg)" % [k, apart.motion])


## A humanoid of `height`; with `renamed`, every bone called rig_NAME (a bone map finds them).
func _humanoid_of(height: float, renamed: bool) -> Skeleton3D:
	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, height)
	if renamed:
		for bone in skeleton.get_bone_count():
			skeleton.set_bone_name(bone, "rig_" + skeleton.get_bone_name(bone))
	return skeleton


func _renamed_bone_map() -> BoneMap:
	var bone_map := BoneMap.new()
	bone_map.profile = SkeletonProfileHumanoid.new()
	for name in CadenzaHumanoid.joint_names():
		bone_map.set_skeleton_bone_name(name, "rig_" + name)
	return bone_map


## Plays the clicks live, frame n heard at n / fps s, and compares each frame's pose with key n.
func _played_against(baked: Animation, fps: int) -> Dictionary:
	var skeleton := _humanoid()
	var modifier := MusicGestureModifier3D.new()
	modifier.model = _model()
	skeleton.add_child(modifier)
	var results := await _crowd_played_against([modifier], [baked], fps)
	return results[0]


## Plays the clicks live to every modifier (each the child of its own skeleton, not yet in the
## tree), frame n heard at n / fps s by all of them, and compares the first bakes.size() modifiers'
## pose each frame with key n of their bake.
func _crowd_played_against(
	modifiers: Array[MusicGestureModifier3D], bakes: Array[Animation], fps: int
) -> Array[Dictionary]:
	var stage := Node3D.new()
	var player := AudioStreamPlayer.new()
	player.stream = _clicks
	stage.add_child(player)
	var skeletons: Array[Skeleton3D] = []
	for modifier in modifiers:
		var skeleton: Skeleton3D = modifier.get_parent()
		if skeleton.get_parent():
			skeleton.get_parent().remove_child(skeleton)  # from the stage it was played on before
		skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
		stage.add_child(skeleton)
		skeletons.append(skeleton)
	var cue := Cue.new()
	cue.player = player
	skeletons[0].add_child(cue)
	skeletons[0].move_child(cue, 0)  # before the first modifier: modifiers run in child order
	add_child_autofree(stage)
	for modifier in modifiers:
		modifier.source = modifier.get_path_to(player)
	var recorders: Array[Dictionary] = []
	for k in bakes.size():
		recorders.append(_recorder(skeletons[k], bakes[k]))
	# Another character listening to the player makes the stream's analysis, which every modifier
	# of the stream shares: ready before the first frame compared, as a bake's is.
	var listener := _rigged()
	listener.source = listener.get_path_to(player)
	player.play()
	for wait in 20:
		await get_tree().process_frame
		OS.delay_msec(10)
	listener.get_parent().queue_free()
	# Gone before the first frame compared: a player is asked once a frame, by its first listener,
	# and this one, updating with the game, could ask before the cue's seek.
	await get_tree().process_frame
	var late_before: Array[int] = []
	for modifier in modifiers:
		late_before.append(modifier.get_late_predictions())
	var started := Time.get_ticks_usec()
	for n in int(PLAYED_SECONDS * fps) + 1:
		for recorder in recorders:
			recorder.latest[0] = {}
		await _heard(skeletons, cue, float(n) / fps, fps)
		for recorder in recorders:
			var latest: Dictionary = recorder.latest[0]
			recorder.poses.append(latest if not latest.is_empty() else recorder.read.call())
		# Frames at the game's pace, as the model's worker meets them in a game.
		OS.delay_usec(maxi(0, started + int((n + 1) * 1e6 / fps) - Time.get_ticks_usec()))
	player.stop()
	var results: Array[Dictionary] = []
	for k in bakes.size():
		results.append(_apart(recorders[k], bakes[k], skeletons[k]))
		results[k].late = modifiers[k].get_late_predictions() - late_before[k]
	# The characters can be played again, on a new stage.
	for recorder in recorders:
		recorder.skeleton.skeleton_updated.disconnect(recorder.on_update)
		recorder.erase("on_update")  # it holds the recorder
	cue.free()
	return results


## What records a skeleton's pose every frame it updates, for the bones `baked` has tracks of.
func _recorder(skeleton: Skeleton3D, baked: Animation) -> Dictionary:
	var tracks := {}  # bone -> [rotation track, position track]
	for t in baked.get_track_count():
		var bone := skeleton.find_bone(str(baked.track_get_path(t)).get_slice(":", 1))
		if not tracks.has(bone):
			tracks[bone] = [-1, -1]
		tracks[bone][0 if baked.track_get_type(t) == Animation.TYPE_ROTATION_3D else 1] = t
	# latest: the frame's modified pose; the skeleton signals none when the pose is its rest.
	var recorder := {"tracks": tracks, "poses": [], "latest": [{}]}
	recorder.read = func() -> Dictionary:
		var pose := {}
		for bone in tracks:
			pose[bone] = [
				skeleton.get_bone_pose_rotation(bone), skeleton.get_bone_pose_position(bone)
			]
		return pose
	recorder.skeleton = skeleton
	recorder.on_update = func(): recorder.latest[0] = recorder.read.call()
	skeleton.skeleton_updated.connect(recorder.on_update)
	return recorder


## How far a recorded performance is from its bake: worst angle and distance over the frames,
## and the range of the head's nod in the bake (that the keys compared move).
func _apart(recorder: Dictionary, baked: Animation, skeleton: Skeleton3D) -> Dictionary:
	var tracks: Dictionary = recorder.tracks
	var poses: Array = recorder.poses
	var result := {"degrees": 0.0, "metres": 0.0, "frames": poses.size(), "motion": 0.0}
	var head := maxi(skeleton.find_bone("Head"), skeleton.find_bone("rig_Head"))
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
func _heard(skeletons: Array[Skeleton3D], cue: Cue, seconds: float, fps: int) -> void:
	cue.at = seconds
	var until := Time.get_ticks_msec() + 500
	while (
		seconds == 0.0
		and AudioServer.get_time_since_last_mix() > 0.004
		and Time.get_ticks_msec() < until
	):
		OS.delay_usec(100)
	AudioServer.lock()  # no mix between the cue's seek and the modifier: the audio thread waits
	for skeleton in skeletons:
		skeleton.advance(1.0 / fps)  # a skeleton updates at the end of the frame: wait for it
	await get_tree().process_frame
	AudioServer.unlock()
