extends RefCounted
## Bakes a MusicGestureModifier3D's gestures to an animation file: what the editor's "Bake
## Animation" button does, usable from any script:
##   const Bake := preload("res://addons/cadenza/bake.gd")
##   Bake.bake_to_file(modifier, "res://dance.res")


## Bakes the gestures `modifier` makes to its source player's stream and saves them at `path`
## (.res or .tres). An existing file is kept unless `overwrite`; the file appears whole or not at
## all. Returns OK, or the error after saying why in the Output panel.
static func bake_to_file(
	modifier: MusicGestureModifier3D, path: String, fps := 30, overwrite := false
) -> Error:
	var player := modifier.get_node_or_null(modifier.source)
	if not (player is AudioStreamPlayer or player is AudioStreamPlayer3D) or player.stream == null:
		push_error("Cadenza: to bake, set the modifier's source to a player with a stream.")
		return ERR_UNCONFIGURED
	if path.get_extension() not in ["res", "tres"]:
		push_error("Cadenza: bake to a .res or .tres file, not '%s'." % path)
		return ERR_FILE_BAD_PATH
	if FileAccess.file_exists(path) and not overwrite:
		push_error("Cadenza: '%s' exists; it was left as it is." % path)
		return ERR_ALREADY_EXISTS
	var animation: Animation = modifier.bake_animation(player.stream, fps)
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
