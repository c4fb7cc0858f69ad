@tool
extends RefCounted
## The shipped gesture presets, handed out as copies: choosing one gives a character its own
## profile to tune, embedded in its scene, so the shared files in addons/cadenza/presets/ stay as
## shipped. The modifier's inspector shows the picker above its profile (preset_inspector.gd).

const FOLDER := "res://addons/cadenza/presets/"
const PICKER_NAME := "CadenzaPresetPicker"
const REFRESH_SECONDS := 0.25


## The presets' files, in the folder's order.
static func preset_paths() -> PackedStringArray:
	var paths := PackedStringArray()
	for file in ResourceLoader.list_directory(FOLDER):
		if file.get_extension() == "tres":
			paths.append(FOLDER + file)
	return paths


## Whether `profile` is one of the shipped files itself, which every character using it shares.
static func is_shared(profile: Resource) -> bool:
	return profile != null and profile.resource_path.begins_with(FOLDER)


## Gives `modifier` its own copy of the profile at `path`, as one action of `undo_redo` (the
## editor's EditorUndoRedoManager, or an UndoRedo), and returns the copy.
static func choose(modifier: Object, path: String, undo_redo: Object) -> Resource:
	var copy: Resource = load(path).duplicate()
	copy.resource_name = path.get_file().get_basename().capitalize() + " (copy)"
	undo_redo.create_action("Set %s's Profile to a Copy of %s" % [modifier.name, path.get_file()])
	undo_redo.add_do_property(modifier, "profile", copy)
	undo_redo.add_undo_property(modifier, "profile", modifier.profile)
	undo_redo.commit_action()
	return copy


## The rows shown above the modifier's profile: a Preset dropdown, and while the profile is a
## shipped file itself, a note saying so with a button that makes it a copy.
static func picker(modifier: Object, undo_redo: Object) -> Control:
	var box := VBoxContainer.new()
	box.name = PICKER_NAME
	var row := HBoxContainer.new()
	var title := Label.new()
	title.text = "Preset"
	title.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	row.add_child(title)
	var options := OptionButton.new()
	options.name = "Presets"
	options.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	options.tooltip_text = (
		"Gives this character its own copy of a shipped preset to tune.\n"
		+ "The files in %s stay as shipped." % FOLDER
	)
	options.add_item("Copy a Preset...")
	options.set_item_disabled(0, true)
	var paths := preset_paths()
	for path in paths:
		options.add_item(path.get_file().get_basename().capitalize())
	options.item_selected.connect(
		func(index: int) -> void:
			options.select(0)
			if index > 0:
				choose(modifier, paths[index - 1], undo_redo)
	)
	row.add_child(options)
	box.add_child(row)

	var shared := HBoxContainer.new()
	shared.name = "Shared"
	var note := Label.new()
	note.name = "Note"
	note.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	note.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	note.add_theme_color_override("font_color", Color(1.0, 0.8, 0.4))
	shared.add_child(note)
	var make_local := Button.new()
	make_local.name = "MakeLocal"
	make_local.text = "Make Local"
	make_local.tooltip_text = "Replace it with a copy of this character's own."
	make_local.pressed.connect(
		func() -> void:
			if is_shared(modifier.profile):
				choose(modifier, modifier.profile.resource_path, undo_redo)
	)
	shared.add_child(make_local)
	box.add_child(shared)

	var refresh := func() -> void:
		var profile: Resource = modifier.profile
		shared.visible = is_shared(profile)
		if shared.visible:
			note.text = (
				"The profile is the shipped %s itself: changing it changes every character using it."
				% profile.resource_path.get_file()
			)
	refresh.call()
	# The profile can change without the inspector being rebuilt (undo, a script, the slot itself).
	var timer := Timer.new()
	timer.wait_time = REFRESH_SECONDS
	timer.autostart = true
	timer.timeout.connect(refresh)
	box.add_child(timer)
	return box
