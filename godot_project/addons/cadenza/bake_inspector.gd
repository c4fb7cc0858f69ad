@tool
extends EditorInspectorPlugin
## The Bake Animation button: asks where to save (the file dialog asks before replacing a file),
## then bakes through bake.gd.

const Bake := preload("res://addons/cadenza/bake.gd")


func _can_handle(object: Object) -> bool:
	return object is MusicGestureModifier3D


func _parse_end(object: Object) -> void:
	var button := Button.new()
	button.text = "Bake Animation..."
	button.tooltip_text = "Bake the gestures to the source's music as an editable Animation file."
	button.pressed.connect(_ask_where.bind(object))
	add_custom_control(button)


func _ask_where(modifier: MusicGestureModifier3D) -> void:
	var dialog := EditorFileDialog.new()
	dialog.file_mode = EditorFileDialog.FILE_MODE_SAVE_FILE
	dialog.add_filter("*.res", "Binary resource")
	dialog.add_filter("*.tres", "Text resource")
	dialog.current_file = modifier.name.to_snake_case() + "_gestures.res"
	dialog.file_selected.connect(
		func(path: String) -> void:
			if Bake.bake_to_file(modifier, path, 30, true) == OK:
				EditorInterface.get_resource_filesystem().scan()
			dialog.queue_free()
	)
	dialog.canceled.connect(dialog.queue_free)
	EditorInterface.get_base_control().add_child(dialog)
	dialog.popup_file_dialog()
