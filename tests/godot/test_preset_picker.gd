extends "../godot_runner/test_case.gd"
## The Preset picker the modifier's inspector shows above its profile (addons/cadenza/
## preset_picker.gd): a chosen preset becomes the character's own copy, one undoable step, and the
## shipped files are never what is edited. Here it runs with an UndoRedo; in the editor it gets the
## EditorUndoRedoManager (tests/python/test_preset_picker.py drives it there).

const Presets := preload("res://addons/cadenza/preset_picker.gd")
const NORMAL := "res://addons/cadenza/presets/normal.tres"


func _modifier(profile: Resource) -> MusicGestureModifier3D:
	var modifier := MusicGestureModifier3D.new()
	modifier.profile = profile
	add_child_autofree(modifier)
	return modifier


func _option(picker: Control, text: String) -> int:
	var options: OptionButton = picker.find_child("Presets", true, false)
	for i in options.item_count:
		if options.get_item_text(i) == text:
			return i
	return -1


func test_it_offers_every_shipped_preset() -> void:
	var picker := Presets.picker(_modifier(null), autofree(UndoRedo.new()))
	autofree(picker)
	var options: OptionButton = picker.find_child("Presets", true, false)
	var offered := []
	for i in range(1, options.item_count):
		offered.append(options.get_item_text(i))
	offered.sort()
	assert_eq(offered, ["Exaggerated", "Normal", "Rhythmic", "Still"])
	assert_true(options.is_item_disabled(0), "the first item only says what to do")


func test_choosing_a_preset_gives_the_character_its_own_copy_undoably() -> void:
	var shipped: Resource = load(NORMAL)
	var modifier := _modifier(shipped)
	var undo_redo: UndoRedo = autofree(UndoRedo.new())
	var picker := Presets.picker(modifier, undo_redo)
	add_child_autofree(picker)
	assert_true(picker.find_child("Shared", true, false).visible, "it says the profile is shared")
	var options: OptionButton = picker.find_child("Presets", true, false)
	var exaggerated := _option(picker, "Exaggerated")
	options.select(exaggerated)
	options.item_selected.emit(exaggerated)
	var copy: Resource = modifier.profile
	assert_true(
		copy != load("res://addons/cadenza/presets/exaggerated.tres"), "a copy, not the file"
	)
	assert_eq(copy.resource_path, "", "embedded in the scene, saved with it")
	assert_eq(copy.to_text(), GestureProfile.preset("exaggerated").to_text())
	assert_eq(copy.resource_name, "Exaggerated (copy)")
	assert_eq(options.selected, 0, "the picker is ready for the next choice")
	copy.energy = 0.2
	assert_almost_eq(load("res://addons/cadenza/presets/exaggerated.tres").energy, 1.6, 1e-6)
	await wait_frames(1)
	await get_tree().create_timer(Presets.REFRESH_SECONDS * 2).timeout
	assert_false(picker.find_child("Shared", true, false).visible, "a copy is the character's own")
	assert_true(undo_redo.undo())
	assert_eq(modifier.profile, shipped, "undone, the profile is what it was")
	assert_true(undo_redo.redo())
	assert_eq(modifier.profile, copy)


func test_make_local_replaces_a_shipped_file_with_a_copy() -> void:
	var modifier := _modifier(load(NORMAL))
	var picker := Presets.picker(modifier, autofree(UndoRedo.new()))
	autofree(picker)
	var note: Label = picker.find_child("Note", true, false)
	assert_true("normal.tres" in note.text, note.text)
	picker.find_child("MakeLocal", true, false).pressed.emit()
	assert_false(Presets.is_shared(modifier.profile))
	assert_eq(modifier.profile.to_text(), load(NORMAL).to_text())
	assert_true(Presets.is_shared(load(NORMAL)))
