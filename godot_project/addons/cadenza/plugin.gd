@tool
extends EditorPlugin
## Adds to the inspector of every MusicGestureModifier3D a "Bake Animation..." button and a Preset
## picker that gives the character its own copy of a shipped preset; and makes undoing a
## GestureProfile's Style macro put back every detail it wrote.

## The GestureProfile properties that write other fields when set.
const MACROS := ["rhythm_versus_melody", "calm_versus_restless"]

var _inspector: EditorInspectorPlugin
var _presets: EditorInspectorPlugin


func _enter_tree() -> void:
	_inspector = preload("res://addons/cadenza/bake_inspector.gd").new()
	add_inspector_plugin(_inspector)
	_presets = preload("res://addons/cadenza/preset_inspector.gd").new()
	add_inspector_plugin(_presets)
	add_undo_redo_inspector_hook_callback(_undo_what_a_macro_writes)


func _exit_tree() -> void:
	remove_inspector_plugin(_inspector)
	remove_inspector_plugin(_presets)
	remove_undo_redo_inspector_hook_callback(_undo_what_a_macro_writes)


## The inspector undoes a property by setting it back, which for a macro writes the details from
## where it was: details tuned before the macro moved would be lost. So the same undo step also
## sets every saved field back as it was.
func _undo_what_a_macro_writes(
	undo_redo: EditorUndoRedoManager, object: Object, property: String, _value: Variant
) -> void:
	if not (object is GestureProfile and property in MACROS):
		return
	for field in ClassDB.class_get_property_list("GestureProfile", true):
		if field.usage & PROPERTY_USAGE_STORAGE:
			undo_redo.add_undo_property(object, field.name, object.get(field.name))
