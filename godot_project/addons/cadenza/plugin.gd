@tool
extends EditorPlugin
## Adds to the inspector of every MusicGestureModifier3D a "Bake Animation..." button and a Preset
## picker that gives the character its own copy of a shipped preset.

var _inspector: EditorInspectorPlugin
var _presets: EditorInspectorPlugin


func _enter_tree() -> void:
	_inspector = preload("res://addons/cadenza/bake_inspector.gd").new()
	add_inspector_plugin(_inspector)
	_presets = preload("res://addons/cadenza/preset_inspector.gd").new()
	add_inspector_plugin(_presets)


func _exit_tree() -> void:
	remove_inspector_plugin(_inspector)
	remove_inspector_plugin(_presets)
