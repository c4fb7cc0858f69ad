@tool
extends EditorInspectorPlugin
## The Bake Animation button: asks where to save (the file dialog asks before replacing a file),
## then bakes through bake.gd, a slice each frame, with a progress bar.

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
			dialog.queue_free()
			_bake_with_progress(modifier, path)
	)
	dialog.canceled.connect(dialog.queue_free)
	EditorInterface.get_base_control().add_child(dialog)
	dialog.popup_file_dialog()


func _bake_with_progress(modifier: MusicGestureModifier3D, path: String) -> void:
	var progress := AcceptDialog.new()
	progress.title = "Baking gestures"
	progress.dialog_text = "Baking %s to %s" % [modifier.name, path.get_file()]
	progress.get_ok_button().hide()  # it closes itself when the file is written
	var bar := ProgressBar.new()
	bar.custom_minimum_size = Vector2(320, 0)
	progress.add_child(bar)
	EditorInterface.get_base_control().add_child(progress)
	progress.popup_centered()
	var error: Error = await Bake.bake_to_file_in_steps(
		modifier, path, 30, true, func(fraction: float) -> void: bar.value = fraction * 100.0
	)
	progress.queue_free()
	if error == OK:
		EditorInterface.get_resource_filesystem().scan()
