extends PanelContainer
## The designer's panel beside the stage: open a file, play/pause and seek, pick a preset, choose
## where the gestures come from (learned, procedural or both), tune the GestureProfile (its Style
## controls first, every detail below them) and the character's expressiveness, switch to the thesis
## view, and watch loudness, pitch and the beat. The profile's controls are made from its property
## list (groups, ranges, choices), so they always match what the designer sets in the inspector.

const PRESETS := "res://addons/cadenza/presets/"
const MidiInputs := preload("midi_inputs.gd")
# Where the gestures come from: [mix_learned, the procedural gestures on]. Both is the shipped
# blend, whose learned share is low because the model's motion is not timed to the notes
# (training/README.md). Learned only sets the gestures' weights to 0, and the panel keeps them for
# when the procedural gestures come back.
const SOURCES := {
	"Learned + procedural": [0.3, true],
	"Learned only": [1.0, false],
	"Procedural only": [0.0, true],
}
const GESTURE_WEIGHTS := [
	"head_bob_weight",
	"pulse_weight",
	"sway_weight",
	"shrug_weight",
	"pitch_follow_weight",
	"lift_weight",
	"phrase_weight",
]
# A setting's unit, said by the end of its name: the row shows the name without it, the value
# with it.
const UNITS := [
	["_degrees_per_octave", " °/octave"],
	["_degrees", " °"],
	["_seconds", " s"],
	["_centimetres", " cm"],
	["_db", " dB"],
	["_per_minute", " /min"],
]
const LOUDNESS_FLOOR_DB := -60.0
const PITCH_RANGE := [36.0, 96.0]  # MIDI notes the pitch meter spans (C2 to C7)
const NOTE_NAMES := ["C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"]
const BEAT_FADE_PER_SECOND := 4.0

var play_button := Button.new()
var position_slider := HSlider.new()
var preset_picker := OptionButton.new()
var source_picker := OptionButton.new()
var expressiveness_slider := HSlider.new()
var thesis_toggle := CheckButton.new()
var loudness_meter := ProgressBar.new()
var pitch_meter := ProgressBar.new()
var beat_light := ColorRect.new()
## The profile's sliders, by property name.
var profile_sliders := {}
## Every control of the profile (sliders, number fields, choices), by property name, in the panel's
## order: the Style group's first.
var profile_controls := {}
## Shows the Details group's controls, folded at first as in the inspector.
var details_toggle := CheckButton.new()
## The connected MIDI instruments and the one heard (res://demo/midi_inputs.gd).
var midi_inputs := MidiInputs.new()

var _stage: Node3D
var _status := Label.new()
var _time := Label.new()
var _pitch_name := Label.new()
var _loudness_db := Label.new()
var _open_dialog := FileDialog.new()
var _presets := PackedStringArray()
var _dragging := false
var _details: Array[Control] = []
var _kept_weights := {}  # the gestures' weights while Learned only has them at 0


## Builds the panel for `stage` (res://demo/stage.gd).
func setup(stage: Node3D) -> void:
	_stage = stage
	anchor_left = 1.0
	anchor_right = 1.0
	anchor_bottom = 1.0
	offset_left = -400.0
	grow_horizontal = Control.GROW_DIRECTION_BEGIN
	var rows := VBoxContainer.new()
	add_child(rows)
	_status.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	rows.add_child(_status)
	rows.add_child(_transport())
	rows.add_child(_meters())
	rows.add_child(_character())
	var hint := Label.new()
	hint.text = "Live: a MIDI keyboard, or keys A-L (W E T Y U O sharps), Z/X octave; Ctrl+Q quits"
	hint.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	rows.add_child(hint)
	midi_inputs.own_notes = func() -> bool: return stage.midi_file.playing
	if DisplayServer.get_name() != "headless":
		midi_inputs.reopen_inputs = stage.reopen_midi_inputs
	rows.add_child(midi_inputs)
	var scroll := ScrollContainer.new()
	scroll.size_flags_vertical = Control.SIZE_EXPAND_FILL
	scroll.horizontal_scroll_mode = ScrollContainer.SCROLL_MODE_DISABLED
	var sliders := VBoxContainer.new()
	sliders.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	scroll.add_child(sliders)
	rows.add_child(scroll)
	_profile_sliders(sliders)
	var preset := _presets.find(stage.preset.get_file())
	if preset >= 0:
		preset_picker.select(preset)
	stage.modifier.beat.connect(func(_index, strength): beat_light.color.a = 0.4 + 0.6 * strength)
	_refresh()


func _process(delta: float) -> void:
	var music: AudioStreamPlayer = _stage.music
	_status.text = _stage.music_status
	play_button.text = "Pause" if _stage.is_playing() else "Play"
	var length := music.stream.get_length() if music.stream else 0.0
	position_slider.max_value = maxf(length, 0.001)
	var heard := music.get_playback_position() if music.playing or music.stream_paused else 0.0
	if not _dragging:
		position_slider.set_value_no_signal(heard)
	_time.text = "%d:%02d / %d:%02d" % [heard / 60, fmod(heard, 60), length / 60, fmod(length, 60)]
	var features: Dictionary = _stage.modifier.get_features()
	loudness_meter.value = features.loudness
	_loudness_db.text = "%.0f dB" % features.loudness
	var voiced: bool = features.voiced > 0.5
	pitch_meter.value = features.pitch if voiced else pitch_meter.min_value
	var note := roundi(features.pitch)
	_pitch_name.text = "%s%d" % [NOTE_NAMES[note % 12], note / 12 - 1] if voiced else "-"
	beat_light.color.a = move_toward(beat_light.color.a, 0.0, BEAT_FADE_PER_SECOND * delta)


## Applies the preset at `index` of the picker: the character gets its own copy to tune.
func apply_preset(index: int) -> void:
	preset_picker.select(index)
	_stage.modifier.profile = load(PRESETS + _presets[index]).duplicate()
	_kept_weights = {}
	_refresh()


func _transport() -> Control:
	var box := VBoxContainer.new()
	var buttons := HBoxContainer.new()
	var open := Button.new()
	open.text = "Open audio or MIDI..."
	open.pressed.connect(_open_dialog.popup_centered_ratio.bind(0.6))
	buttons.add_child(open)
	play_button.custom_minimum_size.x = 80
	play_button.pressed.connect(_stage.play_pause)
	buttons.add_child(play_button)
	buttons.add_child(_time)
	box.add_child(buttons)
	position_slider.step = 0.01
	position_slider.drag_started.connect(func(): _dragging = true)
	position_slider.drag_ended.connect(_seek)
	box.add_child(position_slider)
	_open_dialog.file_mode = FileDialog.FILE_MODE_OPEN_FILE
	_open_dialog.access = FileDialog.ACCESS_FILESYSTEM
	_open_dialog.use_native_dialog = true
	_open_dialog.filters = PackedStringArray(["*.wav, *.ogg, *.mp3 ; Audio"])
	_open_dialog.file_selected.connect(_stage.load_music)
	add_child(_open_dialog)
	return box


func _seek(_changed: bool) -> void:
	_dragging = false
	var music: AudioStreamPlayer = _stage.music
	if music.playing:
		music.seek(position_slider.value)
	else:
		music.stream_paused = false
		music.play(position_slider.value)


func _meters() -> Control:
	var grid := GridContainer.new()
	grid.columns = 3
	loudness_meter.min_value = LOUDNESS_FLOOR_DB
	loudness_meter.max_value = 0.0
	loudness_meter.show_percentage = false
	_row(grid, "Loudness", loudness_meter, _loudness_db)
	pitch_meter.min_value = PITCH_RANGE[0]
	pitch_meter.max_value = PITCH_RANGE[1]
	pitch_meter.show_percentage = false
	_row(grid, "Pitch", pitch_meter, _pitch_name)
	beat_light.color = Color(1.0, 0.8, 0.3, 0.0)
	beat_light.custom_minimum_size = Vector2(0, 18)
	_row(grid, "Beat", beat_light, Label.new())
	return grid


func _character() -> Control:
	var grid := GridContainer.new()
	grid.columns = 3
	for file in ResourceLoader.list_directory(PRESETS):
		if file.get_extension() == "tres":
			_presets.append(file)
			preset_picker.add_item(file.get_basename().capitalize())
	preset_picker.item_selected.connect(apply_preset)
	_row(grid, "Preset", preset_picker, Label.new())
	for source in SOURCES:
		source_picker.add_item(source)
	source_picker.item_selected.connect(_choose_source)
	_row(grid, "Gestures", source_picker, Label.new())
	var value := Label.new()
	_range_slider(expressiveness_slider, _property_hint(_stage.modifier, "expressiveness"), value)
	expressiveness_slider.value = _stage.modifier.expressiveness
	expressiveness_slider.value_changed.connect(func(v): _stage.modifier.expressiveness = v)
	_row(grid, "Expressiveness", expressiveness_slider, value)
	thesis_toggle.button_pressed = _stage.skeleton.thesis_view
	thesis_toggle.toggled.connect(func(on): _stage.skeleton.thesis_view = on)
	_row(grid, "Thesis view", thesis_toggle, Label.new())
	return grid


func _choose_source(index: int) -> void:
	var source: Array = SOURCES.values()[index]
	var profile: Resource = _stage.modifier.profile
	profile.mix_learned = source[0]
	if source[1] and _procedural_off(profile):
		for weight in GESTURE_WEIGHTS:
			profile.set(weight, _kept_weights.get(weight, 1.0))
	elif not source[1] and not _procedural_off(profile):
		for weight in GESTURE_WEIGHTS:
			_kept_weights[weight] = profile.get(weight)
			profile.set(weight, 0.0)
	_refresh()


static func _procedural_off(profile: Resource) -> bool:
	for weight in GESTURE_WEIGHTS:
		if profile.get(weight) > 0.0:
			return false
	return true


## A control per property of the profile the inspector shows, under its group and subgroup
## headings: a slider for a range, a number field for a whole number with no slider, a choice for
## an enum. The Style group comes first; the Details group's show with the Details toggle.
func _profile_sliders(parent: VBoxContainer) -> void:
	var prefix := ""
	var heading := ""
	var group := ""
	var grid: GridContainer
	for property in _stage.modifier.profile.get_property_list():
		if property.usage & PROPERTY_USAGE_GROUP:
			group = property.name
		if property.usage & (PROPERTY_USAGE_GROUP | PROPERTY_USAGE_SUBGROUP):
			heading = property.name
			prefix = property.hint_string
			if property.name == "Details":
				details_toggle.text = "Details"
				details_toggle.toggled.connect(_show_details)
				parent.add_child(details_toggle)
				heading = ""
			continue
		var shown: bool = (property.usage & PROPERTY_USAGE_EDITOR) != 0
		if not shown or not property.hint in [PROPERTY_HINT_RANGE, PROPERTY_HINT_ENUM]:
			continue
		if heading != "":
			var title := Label.new()
			title.text = heading
			title.add_theme_color_override("font_color", Color(1.0, 0.8, 0.45))
			parent.add_child(title)
			grid = GridContainer.new()
			grid.columns = 3
			parent.add_child(grid)
			if group == "Details":
				_details.append_array([title, grid])
			heading = ""
		var name: String = property.name
		var value := Label.new()
		var control := _profile_control(property, value)
		profile_controls[name] = control
		var label := name.trim_prefix(prefix)
		for unit in UNITS:
			if label.ends_with(unit[0]):
				label = label.trim_suffix(unit[0])
				control.set_meta("unit", unit[1])
		_row(grid, label.capitalize(), control, value)
	_show_details(false)


## The control for `property`, which sets it and shows its value in `value`.
func _profile_control(property: Dictionary, value: Label) -> Control:
	var name: String = property.name
	if property.hint == PROPERTY_HINT_ENUM:
		var choice := OptionButton.new()
		for option in property.hint_string.split(","):
			var parts: PackedStringArray = option.split(":")
			choice.add_item(parts[0], int(parts[1]))
		choice.item_selected.connect(
			func(index: int) -> void: _set_profile(choice.get_item_id(index), name)
		)
		return choice
	if "hide_slider" in property.hint_string:
		var number := SpinBox.new()
		var parts: PackedStringArray = property.hint_string.split(",")
		number.min_value = float(parts[0])
		number.max_value = float(parts[1])
		number.step = float(parts[2])
		number.value_changed.connect(_set_profile.bind(name))
		return number
	var slider := HSlider.new()
	_range_slider(slider, property.hint_string, value)
	slider.value_changed.connect(_set_profile.bind(name))
	profile_sliders[name] = slider
	return slider


func _show_details(shown: bool) -> void:
	details_toggle.set_pressed_no_signal(shown)
	for control in _details:
		control.visible = shown


func _set_profile(value: float, property: String) -> void:
	_stage.modifier.profile.set(property, value)
	_refresh()


## Every control shows the profile as it is now, without setting anything back.
func _refresh() -> void:
	var profile: Resource = _stage.modifier.profile
	for property in profile_controls:
		var control: Control = profile_controls[property]
		if control is OptionButton:
			var choice := control as OptionButton
			choice.select(choice.get_item_index(profile.get(property)))
		elif control is Range:
			(control as Range).set_value_no_signal(profile.get(property))
		if control is HSlider:
			_show_value(control as HSlider)
	var procedural := not _procedural_off(profile)
	var learned: float = profile.mix_learned
	var sources: Array = SOURCES.values()
	var closest := -1
	for i in sources.size():
		if sources[i][1] != procedural:
			continue
		if closest < 0 or absf(sources[i][0] - learned) < absf(sources[closest][0] - learned):
			closest = i
	source_picker.select(maxi(closest, 0))


static func _property_hint(object: Object, name: String) -> String:
	for property in object.get_property_list():
		if property.name == name:
			return property.hint_string
	return ""


## Sets a slider's range from a range hint ("min,max,step[,suffix:unit]"); `value` shows its value.
static func _range_slider(slider: HSlider, hint: String, value: Label) -> void:
	var parts := hint.split(",")
	slider.min_value = float(parts[0])
	slider.max_value = float(parts[1])
	slider.step = float(parts[2]) if parts.size() > 2 else 0.0
	var unit := ""
	for part in parts.slice(3):
		if part.begins_with("suffix:"):
			unit = " " + part.trim_prefix("suffix:")
	slider.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	slider.custom_minimum_size.x = 110
	value.custom_minimum_size.x = 70
	slider.set_meta("value_label", value)
	slider.set_meta("unit", unit)
	slider.value_changed.connect(func(_v): _show_value(slider))


static func _show_value(slider: HSlider) -> void:
	var label: Label = slider.get_meta("value_label")
	label.text = String.num(slider.value, 3) + slider.get_meta("unit")


static func _row(grid: GridContainer, title: String, control: Control, value: Label) -> void:
	var label := Label.new()
	label.text = title
	label.custom_minimum_size.x = 120
	control.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	grid.add_child(label)
	grid.add_child(control)
	grid.add_child(value)
