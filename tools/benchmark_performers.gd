extends SceneTree
## How much the modifier costs per frame for 1, 10 and 100 performers listening to one player:
##   tools/cadenza build target=template_release
##   tools/cadenza exec godot --headless --path godot_project -s ../tools/benchmark_performers.gd
## Prints figures; asserts nothing. Each performer is a CadenzaHumanoid skeleton in manual update
## mode; a frame is one advance(1/60 s) of every skeleton. In the same run, the same skeletons with
## Godot's own LookAtModifier3D on the head give the peer figure, and without any modifier the
## baseline that both are measured above.

const ClickTrack := preload("../tests/godot/click_track.gd")
const FRAMES := 600
const COUNTS := [1, 10, 100]


func _performers(count: int, kind: String, player: AudioStreamPlayer) -> Array[Skeleton3D]:
	var skeletons: Array[Skeleton3D] = []
	for i in count:
		var skeleton := Skeleton3D.new()
		CadenzaHumanoid.build_skeleton(skeleton, 1.75)
		skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
		if kind == "cadenza":
			skeleton.add_child(MusicGestureModifier3D.new())
		elif kind == "look_at":
			var look := LookAtModifier3D.new()
			look.bone_name = "Head"
			skeleton.add_child(look)
			var target := Node3D.new()
			target.position = Vector3(0.3, 1.7, 1.0)
			skeleton.add_child(target)
		root.add_child(skeleton)
		if kind == "look_at":
			var look: LookAtModifier3D = skeleton.get_child(0)
			look.target_node = look.get_path_to(skeleton.get_child(1))
		if kind == "cadenza":
			var modifier: MusicGestureModifier3D = skeleton.get_child(0)
			modifier.source = modifier.get_path_to(player)
		skeletons.append(skeleton)
	return skeletons


## Microseconds per frame for every skeleton together.
func _time(skeletons: Array[Skeleton3D]) -> float:
	for frame in 10:  # warm up: bones bound, analysis made
		for skeleton in skeletons:
			skeleton.advance(1.0 / 60.0)
		await process_frame
	var start := Time.get_ticks_usec()
	for frame in FRAMES:
		for skeleton in skeletons:
			skeleton.advance(1.0 / 60.0)
		await process_frame
	return float(Time.get_ticks_usec() - start) / FRAMES


func _init() -> void:
	# Headless, the engine sleeps this long every frame it does not draw; the figures need none.
	OS.low_processor_usage_mode_sleep_usec = 0
	var player := AudioStreamPlayer.new()
	player.stream = ClickTrack.make(120.0, 60.0, 1)
	root.add_child.call_deferred(player)
	await process_frame
	player.play()
	await create_timer(0.5).timeout  # the shared analysis gets ahead of the listener
	print("performers  cadenza ms/frame  look-at ms/frame  bare ms/frame  cadenza/look-at")
	for count in COUNTS:
		var result := {}
		for kind in ["bare", "look_at", "cadenza"]:
			var skeletons := _performers(count, kind, player)
			await process_frame
			result[kind] = await _time(skeletons)
			for skeleton in skeletons:
				skeleton.free()
		var cadenza: float = (result.cadenza - result.bare) / 1000.0
		var look_at: float = (result.look_at - result.bare) / 1000.0
		print(
			(
				"%10d  %16.3f  %16.3f  %13.3f  %15.1f"
				% [count, cadenza, look_at, result.bare / 1000.0, cadenza / maxf(look_at, 1e-6)]
			)
		)
	player.stop()  # a player freed while it plays leaves its playback to the audio server at exit
	await create_timer(0.2).timeout
	player.free()
	quit(0)
