extends RefCounted
## Bakes a MusicGestureModifier3D's gestures to an animation file: what the editor's "Bake
## Animation" button does, usable from any script:
##   const Bake := preload("res://addons/cadenza/bake.gd")
##   Bake.bake_to_file(modifier, "res://dance.res")
##   await Bake.bake_to_file_in_steps(modifier, "res://dance.res", 30, false, bar.set_value)


## Bakes the gestures `modifier` makes to its source player's stream and saves them at `path`
## (.res or .tres). An existing file is kept unless `overwrite`; the file appears whole or not at
## all. Returns OK, or the error after saying why in the Output panel.
static func bake_to_file(
	modifier: MusicGestureModifier3D, path: String, fps := 30, overwrite := false
) -> Error:
	var bake: Variant = _begin(modifier, path, fps, overwrite)
	if bake is int:
		return bake
	bake.finish()
	return _save(bake.get_animation(), path)


## The same, a slice each frame so the game or editor stays responsive, calling
## `on_progress(fraction)` as it goes (0 to 1). A coroutine: await it.
static func bake_to_file_in_steps(
	modifier: MusicGestureModifier3D,
	path: String,
	fps := 30,
	overwrite := false,
	on_progress := Callable()
) -> Error:
	var bake: Variant = _begin(modifier, path, fps, overwrite)
	if bake is int:
		return bake
	var tree := Engine.get_main_loop() as SceneTree
	while not bake.process(8.0):  # half a frame at 60 fps
		if on_progress.is_valid():
			on_progress.call(bake.get_progress())
		await tree.process_frame
	if on_progress.is_valid():
		on_progress.call(1.0)
	return _save(bake.get_animation(), path)


static func _player(modifier: MusicGestureModifier3D) -> Node:
	var player := modifier.get_node_or_null(modifier.source)
	if (player is AudioStreamPlayer or player is AudioStreamPlayer3D) and player.stream != null:
		return player
	return null


## A started GestureBake, or the Error that refused it (after saying why).
static func _begin(
	modifier: MusicGestureModifier3D, path: String, fps: int, overwrite: bool
) -> Variant:
	var refusal := _refusal(modifier, path, overwrite)
	if refusal != OK:
		return refusal
	var bake: GestureBake = modifier.start_bake(_player(modifier).stream, fps)
	return bake if bake != null else FAILED


static func _refusal(modifier: MusicGestureModifier3D, path: String, overwrite: bool) -> Error:
	if _player(modifier) == null:
		push_error("Cadenza: to bake, set the modifier's source to a player with a stream.")
		return ERR_UNCONFIGURED
	if path.get_extension() not in ["res", "tres"]:
		push_error("Cadenza: bake to a .res or .tres file, not '%s'." % path)
		return ERR_FILE_BAD_PATH
	if FileAccess.file_exists(path) and not overwrite:
		push_error("Cadenza: '%s' exists; it was left as it is." % path)
		return ERR_ALREADY_EXISTS
	return OK


static func _save(animation: Animation, path: String) -> Error:
	if animation == null:
		return FAILED
	# Saved aside, then moved over the target, so a failed save never leaves half a file.
	var partial := path.get_basename() + ".partial." + path.get_extension()
	var error := ResourceSaver.save(animation, partial)
	if error == OK:
		error = DirAccess.rename_absolute(partial, path)
	if error != OK:
		DirAccess.remove_absolute(partial)
		push_error("Cadenza: cannot write '%s': %s" % [path, error_string(error)])
	return error
