extends "../godot_runner/test_case.gd"
## GestureProfile, the gesture parameters as a resource: its properties come from the core's
## field table, presets from the core's presets, and the shipped .tres files hold exactly those.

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
	assert_eq(values.size(), 48, "one property per core field")
	assert_almost_eq(profile.head_bob_depth_degrees, 6.0, 1e-6)
	var groups := []
	for property in profile.get_property_list():
		if property.usage & (PROPERTY_USAGE_GROUP | PROPERTY_USAGE_SUBGROUP):
			groups.append([property.name, property.hint_string])
		if property.name == "head_bob_depth_degrees":
			assert_eq(property.hint_string, "0.000000,20.000000,0.001000,suffix:°")
	assert_has(groups, ["Mix", "mix_"])
	assert_has(groups, ["Gestures", ""])
	assert_has(groups, ["Head Bob", "head_bob_"])
	assert_has(groups, ["Pitch Follow", "pitch_follow_"])
	profile.head_bob_depth_degrees = 8.5
	assert_almost_eq(profile.head_bob_depth_degrees, 8.5, 1e-6)
	profile.head_bob_depth_degrees = 500.0
	assert_almost_eq(profile.head_bob_depth_degrees, 20.0, 1e-6, "clamped to its range")
	profile.sway_period_beats = 3.0
	assert_eq(profile.sway_period_beats, 4.0, "sways stay on the bar")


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
	assert_true(still.mix_expressiveness < normal.mix_expressiveness)
	assert_true(normal.mix_expressiveness < exaggerated.mix_expressiveness)
	assert_eq(GestureProfile.preset("rhythmic").sway_period_beats, 1.0)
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
