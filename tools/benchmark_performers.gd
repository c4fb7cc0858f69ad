extends SceneTree
## What the modifier costs a game's frame for a crowd listening to one player:
##   tools/cadenza exec python3 tools/benchmark_performers.py [--counts 1,10,100,1000] [--frames N]
## (which runs this script on the release library), or, on whatever library the project's own
## .gdextension gives Godot's build (the debug one for the editor's binary):
##   tools/cadenza exec godot --headless --audio-driver Dummy --path godot_project \
##       -s ../tools/benchmark_performers.gd -- [--counts 1,10,100] [--frames 600] [--repeats 3]
##       [--kinds K,...] [--bake MUSIC.wav]
## Prints figures; asserts nothing. Each performer is a CadenzaHumanoid skeleton in manual update
## mode; a frame is one advance(1/60 s) of every skeleton, then one engine frame. In the same run,
## the same skeletons with Godot's own LookAtModifier3D on the head give the peer figure, Godot's
## own CopyTransformModifier3D writing the same 14 bones as Cadenza (each of its 14 settings turns
## one bone 30 % of the way to the next one's pose) the peer that moves as many bones, and
## without any modifier the baseline every figure is measured above. Cadenza runs twice: with no
## model, and with the shipped model on every performer. Each kind runs --repeats times, taking
## turns with the others, and the least time of its runs is its figure (a shared machine only ever
## adds time).

const ClickTrack := preload("../tests/godot/click_track.gd")
const MODEL := "res://addons/cadenza/models/default.onnx"
const KINDS := ["bare", "look_at", "copy_transform", "cadenza", "cadenza_model"]
const COPY_AMOUNT := 0.3
const WARMUP_FRAMES := 10  # bones bound, the model's batch joined
const ANALYSIS_SECONDS := 4.0
const BAKE_FPS := 30

var _frames := 600
var _repeats := 3
var _bake_music := ""
var _counts: Array[int] = [1, 10, 100]
var _kinds: Array = KINDS


## The bake of a piece (--bake FILE.wav) at BAKE_FPS, without and with the model: the least wall
## time of the repeats, and how many times real time that is.
func _bake_figures() -> void:
	var music := AudioStreamWAV.load_from_file(_bake_music)
	if music == null:
		printerr("benchmark_performers: cannot read %s" % _bake_music)
		return
	var rig := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(rig, 1.75)
	var baker := MusicGestureModifier3D.new()
	rig.add_child(baker)
	root.add_child(rig)
	print("bake of %.1f s of music at %d fps  wall s  x real time" % [music.get_length(), BAKE_FPS])
	for with_model in [false, true]:
		baker.model = load(MODEL) if with_model else null
		var least := INF
		for repeat in _repeats:
			var start := Time.get_ticks_usec()
			baker.bake_animation(music, BAKE_FPS)
			least = minf(least, (Time.get_ticks_usec() - start) / 1e6)
		print(
			(
				"%-36s  %6.3f  %12.0f"
				% ["shipped model" if with_model else "no model", least, music.get_length() / least]
			)
		)
	rig.free()


func _parse(args: PackedStringArray) -> String:
	var i := 0
	while i < args.size():
		if i + 1 >= args.size():
			return "%s needs a value" % args[i]
		if args[i] == "--frames":
			_frames = int(args[i + 1])
		elif args[i] == "--bake":
			_bake_music = args[i + 1]
		elif args[i] == "--repeats":
			_repeats = int(args[i + 1])
		elif args[i] == "--kinds":  # some of KINDS only, for a profile of one
			_kinds = Array(args[i + 1].split(","))
		elif args[i] == "--counts":
			_counts.clear()
			for count in args[i + 1].split(","):
				_counts.append(int(count))
		else:
			return "unknown option %s" % args[i]
		i += 2
	return ""


func _performers(count: int, kind: String, player: AudioStreamPlayer) -> Array[Skeleton3D]:
	var model: GestureModel = load(MODEL) if kind == "cadenza_model" else null
	var skeletons: Array[Skeleton3D] = []
	for i in count:
		var skeleton := Skeleton3D.new()
		CadenzaHumanoid.build_skeleton(skeleton, 1.75)
		skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
		root.add_child(skeleton)
		if kind.begins_with("cadenza"):
			var modifier := MusicGestureModifier3D.new()
			modifier.model = model
			skeleton.add_child(modifier)
			modifier.source = modifier.get_path_to(player)
		elif kind == "look_at":
			var look := LookAtModifier3D.new()
			look.bone_name = "Head"
			var target := Node3D.new()
			target.position = Vector3(0.3, 1.7, 1.0)
			skeleton.add_child(look)
			skeleton.add_child(target)
			look.target_node = look.get_path_to(target)
		elif kind == "copy_transform":
			skeleton.add_child(_copy_transform_modifier())
		skeletons.append(skeleton)
	return skeletons


func _copy_transform_modifier() -> CopyTransformModifier3D:
	# The bones Cadenza writes on a CadenzaHumanoid, for the peer that writes as many.
	var bones := CadenzaHumanoid.joint_names()
	var copy := CopyTransformModifier3D.new()
	copy.setting_count = bones.size()
	for k in bones.size():
		copy.set_apply_bone_name(k, bones[k])
		copy.set_reference_bone_name(k, bones[(k + 1) % bones.size()])
		copy.set_amount(k, COPY_AMOUNT)
	return copy


## Microseconds per frame for every skeleton together.
func _time(skeletons: Array[Skeleton3D]) -> float:
	for frame in WARMUP_FRAMES:
		for skeleton in skeletons:
			skeleton.advance(1.0 / 60.0)
		await process_frame
	var start := Time.get_ticks_usec()
	for frame in _frames:
		for skeleton in skeletons:
			skeleton.advance(1.0 / 60.0)
		await process_frame
	return float(Time.get_ticks_usec() - start) / _frames


## The library Godot loaded for this build of itself, as the project's .gdextension names it.
func _library() -> String:
	var config := ConfigFile.new()
	config.load("res://addons/cadenza/cadenza.gdextension")
	var tag := "debug" if OS.is_debug_build() else "release"
	return config.get_value("libraries", "linux.%s.x86_64" % tag, "?")


func _init() -> void:
	var problem := _parse(OS.get_cmdline_user_args())
	if not problem.is_empty():
		printerr("benchmark_performers: " + problem)
		quit(2)
		return
	# Headless, the engine sleeps this long every frame it does not draw; the figures need none.
	OS.low_processor_usage_mode_sleep_usec = 0
	var player := AudioStreamPlayer.new()
	player.stream = ClickTrack.make(120.0, 600.0, 1)  # longer than every run together
	root.add_child.call_deferred(player)
	await process_frame
	player.play()
	# The stream is analysed once, ahead, on a thread of its own (about 1.5 s of CPU for these ten
	# minutes): done before any run, so that no run shares the machine with it.
	var listener := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(listener, 1.75)
	var modifier := MusicGestureModifier3D.new()
	listener.add_child(modifier)
	root.add_child(listener)
	modifier.source = modifier.get_path_to(player)
	await create_timer(ANALYSIS_SECONDS).timeout
	print("library: %s; the least of %d runs of %d frames" % [_library(), _repeats, _frames])
	print("ms a frame above bare skeletons; x: the ratio to LookAtModifier3D")
	print(
		(
			"performers  bare skeletons  LookAtModifier3D  CopyTransformModifier3D, 14 bones"
			+ "  Cadenza, no model  Cadenza, shipped model"
		)
	)
	for count in _counts:
		var ms := {}
		for kind in KINDS:
			ms[kind] = NAN if not kind in _kinds else INF
		for repeat in _repeats:  # the runs take turns; the least of each is its figure
			for kind in _kinds:
				var skeletons := _performers(count, kind, player)
				await process_frame
				ms[kind] = minf(ms[kind], await _time(skeletons) / 1000.0)
				for skeleton in skeletons:
					skeleton.free()
				await process_frame  # the freed modifiers' model slots leave the batch
		var look_at: float = maxf(ms.look_at - ms.bare, 1e-6)
		var cadenza: float = ms.cadenza - ms.bare
		var model: float = ms.cadenza_model - ms.bare
		print(
			(
				"%10d  %14.3f  %16.3f  %33.3f  %10.3f (x%4.1f)  %15.3f (x%4.1f)"
				% [
					count,
					ms.bare,
					look_at,
					ms.copy_transform - ms.bare,
					cadenza,
					cadenza / look_at,
					model,
					model / look_at,
				]
			)
		)
	if not _bake_music.is_empty():
		_bake_figures()
	listener.free()
	player.stop()  # a player freed while it plays leaves its playback to the audio server at exit
	await create_timer(0.2).timeout
	player.free()
	quit(0)
