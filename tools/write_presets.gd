extends SceneTree
## Writes the shipped gesture presets as .tres files from the core's presets:
##   tools/cadenza exec godot --headless --path godot_project -s ../tools/write_presets.gd
## tests/godot/test_gesture_profile.gd checks that the files hold exactly the core's values.

const FOLDER := "res://addons/cadenza/presets"


func _init() -> void:
	DirAccess.make_dir_recursive_absolute(FOLDER)
	for name in GestureProfile.get_preset_names():
		var path := "%s/%s.tres" % [FOLDER, name]
		var error := ResourceSaver.save(GestureProfile.preset(name), path)
		if error != OK:
			push_error("cannot write %s: %s" % [path, error_string(error)])
			quit(1)
			return
		print("wrote ", path)
	quit(0)
