@tool
extends EditorInspectorPlugin
## The Preset picker above every MusicGestureModifier3D's profile (preset_picker.gd): a preset
## chosen there becomes the character's own copy, one undoable step.

const Presets := preload("res://addons/cadenza/preset_picker.gd")


func _can_handle(object: Object) -> bool:
	return object is MusicGestureModifier3D


func _parse_property(
	object: Object,
	_type: Variant.Type,
	name: String,
	_hint_type: PropertyHint,
	_hint_string: String,
	_usage_flags: int,
	_wide: bool
) -> bool:
	if name == "profile":
		add_custom_control(Presets.picker(object, EditorInterface.get_editor_undo_redo()))
	return false  # the profile's own editor follows
