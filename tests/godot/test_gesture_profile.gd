extends "../godot_runner/test_case.gd"
## GestureProfile, the gesture parameters as a resource: its properties come from the core's
## field table, presets from the core's presets, and the shipped .tres files hold exactly those. The
## inspector shows the designer's controls first; files saved with the old names still load.

const PRESET_FOLDER := "res://addons/cadenza/presets"


func _parameters(profile: Resource) -> Dictionary:
	var values := {}
	for property in profile.get_property_list():
		if property.usage & PROPERTY_USAGE_EDITOR and property.hint == PROPERTY_HINT_RANGE:
			values[property.name] = profile.get(property.name)
	return values


func test_properties_are_grouped_ranged_and_clamped() -> void:
	var profile: Resource = GestureProfile.new()
	var values := _parameters(profile)
	assert_eq(values.size(), 48, "the designer's three, and one property per detailed core field")
	assert_almost_eq(profile.head_bob_depth_degrees, 6.0, 1e-6)
	var groups := []
	for property in profile.get_property_list():
		if property.usage & (PROPERTY_USAGE_GROUP | PROPERTY_USAGE_SUBGROUP):
			groups.append([property.name, property.hint_string])
		if property.name == "head_bob_depth_degrees":
			assert_eq(
				property.hint_string, "0.000000,20.000000,0.001000", "no suffix: the name says °"
			)
	assert_has(groups, ["Details", ""])
	assert_has(groups, ["Mix", "mix_"])
	assert_has(groups, ["Head Bob", "head_bob_"])
	assert_has(groups, ["Pitch Follow", "pitch_follow_"])
	profile.head_bob_depth_degrees = 8.5
	assert_almost_eq(profile.head_bob_depth_degrees, 8.5, 1e-6)
	profile.head_bob_depth_degrees = 500.0
	assert_almost_eq(profile.head_bob_depth_degrees, 20.0, 1e-6, "clamped to its range")
	profile.sway_period_beats = 3
	assert_eq(profile.sway_period_beats, 4, "sways stay on the bar")


## The property list of the class itself, after Resource's: [name, usage, type, hint, hint_string].
func _own_properties(profile: Resource) -> Array:
	var own := []
	var category := ""
	for property in profile.get_property_list():
		if property.usage & PROPERTY_USAGE_CATEGORY:
			category = property.name
		elif category == "GestureProfile":
			own.append(property)
	return own


func test_the_designers_controls_come_first_the_details_after() -> void:
	var own := _own_properties(GestureProfile.new())
	var shown := []
	for property in own:
		if (
			property.usage
			& (PROPERTY_USAGE_GROUP | PROPERTY_USAGE_SUBGROUP | PROPERTY_USAGE_EDITOR)
		):
			shown.append(property.name)
	assert_eq(
		shown.slice(0, 5),
		["Style", "energy", "rhythm_versus_melody", "calm_versus_restless", "Details"],
		"at most five controls, first"
	)
	assert_eq(shown[5], "Mix", "every detailed field under Details")
	for property in own:
		var name: String = property.name
		if name in ["energy", "rhythm_versus_melody", "calm_versus_restless"]:
			assert_eq(property.type, TYPE_FLOAT, name)
			assert_eq(property.hint, PROPERTY_HINT_RANGE, name)
		for unit in ["degrees", "seconds", "centimetres", "db", "per_minute", "beats"]:
			if unit in name:
				assert_false("suffix:" in property.hint_string, "%s says its unit once" % name)


func test_the_sway_period_is_a_choice_and_the_seed_a_whole_number() -> void:
	var properties := {}
	for property in GestureProfile.new().get_property_list():
		properties[property.name] = property
	var period: Dictionary = properties["sway_period_beats"]
	assert_eq(period.type, TYPE_INT)
	assert_eq(period.hint, PROPERTY_HINT_ENUM)
	assert_eq(period.hint_string, "Free:0,1 Beat:1,2 Beats:2,4 Beats:4")
	var seed: Dictionary = properties["phrase_seed"]
	assert_eq(seed.type, TYPE_INT)
	assert_eq(seed.hint, PROPERTY_HINT_RANGE)
	assert_eq(seed.hint_string, "0,1000000,1,hide_slider", "a number field, no million-step slider")
	var profile: Resource = GestureProfile.new()
	profile.phrase_seed = 42
	assert_eq(profile.phrase_seed, 42)
	assert_eq(typeof(profile.phrase_seed), TYPE_INT)


func test_the_macros_write_the_details_and_a_detail_changes_only_itself() -> void:
	var profile: Resource = GestureProfile.new()
	profile.rhythm_versus_melody = 1.0
	assert_almost_eq(profile.pitch_follow_weight, 2.0, 1e-6, "the melody's gestures grow")
	assert_almost_eq(profile.head_bob_weight, 0.7, 1e-6, "the beat's shrink")
	profile.calm_versus_restless = 0.0
	assert_eq(profile.sway_period_beats, 4, "calm sways over a bar")
	assert_true(profile.phrase_settle_seconds > 2.0, "and settles slowly")
	var before := _parameters(profile)
	profile.head_bob_weight = 0.9
	var after := _parameters(profile)
	for name in before:
		if name != "head_bob_weight":
			assert_eq(after[name], before[name], name)
	assert_almost_eq(profile.rhythm_versus_melody, 1.0, 1e-6, "the macro stays where it was set")
	profile.energy = 1.5
	assert_true(
		"mix.expressiveness = 1.5" in profile.to_text(), "energy is the mix's expressiveness"
	)


func test_what_the_macros_wrote_is_saved_and_loads_without_moving_them() -> void:
	var profile: Resource = GestureProfile.new()
	profile.rhythm_versus_melody = 0.9
	profile.calm_versus_restless = 0.1
	profile.pulse_weight = 1.0  # a detail set back to its default after the macro moved it
	var usage := {}
	for property in profile.get_property_list():
		usage[property.name] = property.usage
	assert_eq(usage["rhythm_versus_melody"] & PROPERTY_USAGE_STORAGE, 0, "shown, not saved")
	assert_ne(usage["style_rhythm_versus_melody"] & PROPERTY_USAGE_STORAGE, 0, "saved, not shown")
	assert_eq(usage["style_rhythm_versus_melody"] & PROPERTY_USAGE_EDITOR, 0)
	var path := "user://cadenza_profile_macros.tres"
	assert_eq(ResourceSaver.save(profile, path), OK)
	var loaded: Resource = ResourceLoader.load(path, "", ResourceLoader.CACHE_MODE_IGNORE)
	assert_eq(_parameters(loaded), _parameters(profile))
	assert_almost_eq(
		loaded.pulse_weight, 1.0, 1e-6, "a default detail is not overwritten by its macro"
	)
	assert_almost_eq(loaded.rhythm_versus_melody, 0.9, 1e-6)
	assert_eq(loaded.to_text(), profile.to_text())
	DirAccess.remove_absolute(path)


## A profile saved before the Style group (by Cadenza 0.1): mix_expressiveness is energy now, and
## mix_procedural, no longer a factor of its own, is folded into the gesture weights it scaled.
func test_a_profile_saved_with_the_old_names_loads_as_it_played() -> void:
	var path := ProjectSettings.globalize_path("res://").path_join(
		"../tests/godot/fixtures/profile_before_the_style_group.tres"
	)
	var old: Resource = ResourceLoader.load(path, "", ResourceLoader.CACHE_MODE_IGNORE)
	assert_not_null(old)
	assert_almost_eq(old.energy, 1.4, 1e-6)
	assert_almost_eq(old.mix_expressiveness, 1.4, 1e-6, "the old name reads too")
	assert_almost_eq(old.mix_learned, 0.5, 1e-6)
	assert_almost_eq(old.head_bob_weight, 0.75, 1e-6, "1.5 of the procedural share 0.5")
	assert_almost_eq(old.pulse_weight, 0.5, 1e-6)
	assert_almost_eq(old.mix_procedural, 1.0, 1e-6, "the share is in the weights now")
	assert_eq(old.sway_period_beats, 1)
	assert_eq(old.phrase_seed, 17)
	assert_almost_eq(old.head_bob_depth_degrees, 8.0, 1e-6)
	var resaved := "user://cadenza_profile_resaved.tres"
	assert_eq(ResourceSaver.save(old, resaved), OK)
	var text := FileAccess.get_file_as_string(resaved)
	assert_false("mix_procedural" in text, text)
	assert_false("mix_expressiveness" in text, text)
	assert_true("energy = 1.4" in text, text)
	DirAccess.remove_absolute(resaved)


func test_changes_are_announced() -> void:
	var profile: Resource = GestureProfile.new()
	var seen := [0]
	profile.changed.connect(func() -> void: seen[0] += 1)
	profile.sway_weight = 0.2
	assert_eq(seen[0], 1)


func test_presets_are_distinct_and_ordered() -> void:
	assert_eq(
		Array(GestureProfile.get_preset_names()), ["still", "normal", "exaggerated", "rhythmic"]
	)
	var still: Resource = GestureProfile.preset("still")
	var normal: Resource = GestureProfile.preset("normal")
	var exaggerated: Resource = GestureProfile.preset("exaggerated")
	assert_true(still.energy < normal.energy)
	assert_true(normal.energy < exaggerated.energy)
	assert_eq(GestureProfile.preset("rhythmic").sway_period_beats, 1)
	assert_true(GestureProfile.preset("rhythmic").rhythm_versus_melody < 0.5, "it keeps the beat")
	assert_true(still.calm_versus_restless < 0.5, "it is calm")
	expect_engine_error("no preset 'loud'")
	assert_null(GestureProfile.preset("loud"))


func test_shipped_preset_files_hold_the_core_presets() -> void:
	for name in GestureProfile.get_preset_names():
		var path := "%s/%s.tres" % [PRESET_FOLDER, name]
		var shipped: Resource = load(path)
		assert_not_null(shipped, path)
		assert_eq(shipped.get_class(), "GestureProfile", path)
		assert_eq(
			_parameters(shipped),
			_parameters(GestureProfile.preset(name)),
			"%s: rerun tools/write_presets.gd" % path
		)


func test_text_round_trip_and_refusal() -> void:
	var profile: Resource = GestureProfile.preset("exaggerated")
	var copy: Resource = GestureProfile.new()
	assert_eq(copy.load_text(profile.to_text()), OK)
	assert_eq(_parameters(copy), _parameters(profile))
	var before := _parameters(copy)
	expect_engine_error('line 2: unknown parameter "sway.wobble"')
	assert_eq(copy.load_text("version = 1\nsway.wobble = 1\n"), ERR_PARSE_ERROR)
	assert_eq(_parameters(copy), before, "a broken text changes nothing")


func test_saved_and_loaded_through_resource_saver() -> void:
	var profile: Resource = GestureProfile.preset("rhythmic")
	profile.head_bob_lead_seconds = 0.03
	var path := "user://cadenza_profile_test.tres"
	assert_eq(ResourceSaver.save(profile, path), OK)
	var loaded: Resource = ResourceLoader.load(path, "", ResourceLoader.CACHE_MODE_IGNORE)
	assert_eq(_parameters(loaded), _parameters(profile))
	DirAccess.remove_absolute(path)
