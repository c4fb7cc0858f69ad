@tool
extends EditorPlugin
## Adds a "Bake Animation..." button to the inspector of every MusicGestureModifier3D.

var _inspector: EditorInspectorPlugin


func _enter_tree() -> void:
	_inspector = preload("res://addons/cadenza/bake_inspector.gd").new()
	add_inspector_plugin(_inspector)


func _exit_tree() -> void:
	remove_inspector_plugin(_inspector)
