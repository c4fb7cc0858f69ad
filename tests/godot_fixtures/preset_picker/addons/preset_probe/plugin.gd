@tool
extends EditorPlugin
## Opens stage.tscn, whose modifier's profile is the shipped normal.tres itself, selects the
## modifier and works its inspector as a designer would: finds the Preset picker above the profile
## and its note that the profile is shared, chooses Exaggerated, edits the copy, undoes and redoes;
## then tunes a detail and moves a Style macro in the profile's inspector and undoes that; and
## saves the scene as a copy. Writes what it saw as JSON to $CADENZA_PROBE_OUT and quits.

const EXAGGERATED := "res://addons/cadenza/presets/exaggerated.tres"


func _enter_tree() -> void:
	_probe.call_deferred()


func _probe() -> void:
	var report := {}
	var shipped := FileAccess.get_file_as_bytes(EXAGGERATED)
	EditorInterface.open_scene_from_path("res://stage.tscn")
	await _wait(0.5)
	var modifier: MusicGestureModifier3D = EditorInterface.get_edited_scene_root().get_node(
		"Body/Gestures"
	)
	EditorInterface.edit_node(modifier)
	await _wait(0.5)
	var inspector := EditorInterface.get_inspector()
	var picker: Control = inspector.find_child("CadenzaPresetPicker", true, false)
	report["picker"] = picker != null
	if picker == null:
		_finish(report)
		return
	var profile_editor: EditorProperty = null
	for editor in inspector.find_children("*", "EditorProperty", true, false):
		if editor.get_edited_property() == &"profile":
			profile_editor = editor
	report["above_profile"] = (
		profile_editor != null
		and picker.get_parent() == profile_editor.get_parent()
		and picker.get_index() < profile_editor.get_index()
	)
	report["shared_note"] = picker.find_child("Shared", true, false).visible
	var options: OptionButton = picker.find_child("Presets", true, false)
	for i in options.item_count:
		if options.get_item_text(i) == "Exaggerated":
			options.select(i)
			options.item_selected.emit(i)
	await _wait(0.5)
	var copy: Resource = modifier.profile
	report["copy_path"] = copy.resource_path
	report["copy_is_the_preset"] = copy.to_text() == GestureProfile.preset("exaggerated").to_text()
	report["note_after"] = picker.find_child("Shared", true, false).visible
	copy.energy = 0.1
	report["file_unchanged"] = (
		FileAccess.get_file_as_bytes(EXAGGERATED) == shipped
		and is_equal_approx(load(EXAGGERATED).energy, 1.6)
	)
	var editor_undo := EditorInterface.get_editor_undo_redo()
	var history := editor_undo.get_history_undo_redo(editor_undo.get_object_history_id(modifier))
	report["action"] = history.get_current_action_name()
	history.undo()
	report["undone"] = modifier.profile.resource_path
	history.redo()
	report["redone"] = modifier.profile == copy
	# A detail tuned by hand, then a Style macro moved, in the profile's own inspector; one undo
	# puts the macro back and the detail as tuned, not as the macro's old place would write it.
	EditorInterface.edit_resource(copy)
	await _wait(0.5)
	_edit_property(inspector, "head_bob_weight", 1.7)
	_edit_property(inspector, "rhythm_versus_melody", 0.9)
	report["macro_moved"] = [copy.rhythm_versus_melody, copy.head_bob_weight]
	var profile_history := editor_undo.get_history_undo_redo(
		editor_undo.get_object_history_id(copy)
	)
	profile_history.undo()
	report["macro_undone"] = [copy.rhythm_versus_melody, copy.head_bob_weight]
	# Saved as the editor saves it (save_scene itself also renders a thumbnail, which headless cannot).
	var scene := PackedScene.new()
	scene.pack(EditorInterface.get_edited_scene_root())
	ResourceSaver.save(scene, "res://saved_stage.tscn")
	var saved := FileAccess.get_file_as_string("res://saved_stage.tscn")
	report["saved_embedded"] = '[sub_resource type="GestureProfile"' in saved
	report["saved_refers_to_presets"] = "presets/" in saved
	_finish(report)


## Sets `property` through its editor in the inspector, as a designer's drag or typing does.
func _edit_property(inspector: EditorInspector, property: StringName, value: Variant) -> void:
	for editor in inspector.find_children("*", "EditorProperty", true, false):
		if editor.get_edited_property() == property and editor.get_edited_object() != null:
			editor.emit_changed(property, value)
			return
	push_error("no editor for " + property)


func _finish(report: Dictionary) -> void:
	var out := FileAccess.open(OS.get_environment("CADENZA_PROBE_OUT"), FileAccess.WRITE)
	out.store_string(JSON.stringify(report))
	out.close()
	get_tree().quit()


func _wait(seconds: float) -> void:
	await get_tree().create_timer(seconds).timeout
