extends "../godot_runner/test_case.gd"
## The binding, seen from a script: Cadenza's classes as the engine registered them. Nothing here
## registers anything; every value comes from the extension's C++ side. That includes the script
## API as GDScript's type checker and the inspector see it: Cadenza's own classes named in property
## and method types, booleans read through is_ getters, and properties shown only while they mean
## something (Godot's _validate_property).

const ClickTrack := preload("click_track.gd")
const CLASSES := [
	"MusicGestureModifier3D", "GestureProfile", "GestureBake", "MidiSequence", "CadenzaHumanoid"
]

const JOINTS := [
	"Hips",
	"Spine",
	"Chest",
	"UpperChest",
	"Neck",
	"Head",
	"LeftShoulder",
	"LeftUpperArm",
	"LeftLowerArm",
	"LeftHand",
	"RightShoulder",
	"RightUpperArm",
	"RightLowerArm",
	"RightHand",
]


func _property(object: Object, name: String) -> Dictionary:
	for property in object.get_property_list():
		if property.name == name:
			return property
	return {}


func _method(cadenza_class: String, name: String) -> Dictionary:
	for method in ClassDB.class_get_method_list(cadenza_class, true):
		if method.name == name:
			return method
	return {}


## Compiles `body` as the body of a function taking a modifier and music, as the editor would
## check a script: OK, or the error the type checker gave (which it also reports).
func _compile(body: String) -> Error:
	var script := GDScript.new()
	script.source_code = (
		"extends RefCounted\n\n\nfunc run(modifier: MusicGestureModifier3D, music: AudioStream):\n"
		+ body
	)
	return script.reload()


## The group and subgroup a property is listed under, as the inspector reads them.
func _group_of(object: Object, name: String) -> Array:
	var group := ""
	var subgroup := ""
	for property in object.get_property_list():
		if property.usage & PROPERTY_USAGE_CATEGORY:
			group = ""
			subgroup = ""
		elif property.usage & PROPERTY_USAGE_GROUP:
			group = property.name
			subgroup = ""
		elif property.usage & PROPERTY_USAGE_SUBGROUP:
			subgroup = property.name
		elif property.name == name:
			return [group, subgroup]
	return []


## A modifier on `skeleton` in the tree, recording each skeleton_bound as [count, missing].
func _bound_modifier(skeleton: Skeleton3D, received: Array) -> MusicGestureModifier3D:
	var modifier := MusicGestureModifier3D.new()
	modifier.skeleton_bound.connect(func(count, missing): received.append([count, missing]))
	skeleton.add_child(modifier)
	add_child_autofree(skeleton)
	return modifier


func _humanoid(height := 1.75) -> Skeleton3D:
	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, height)
	return skeleton


func test_classes_are_registered_with_their_engine_parents():
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	assert_eq(modifier.get_class(), "MusicGestureModifier3D")
	assert_true(modifier is SkeletonModifier3D)
	assert_eq(ClassDB.get_parent_class("MusicGestureModifier3D"), &"SkeletonModifier3D")
	assert_true(ClassDB.can_instantiate("MusicGestureModifier3D"))


func test_abstract_class_is_visible_but_not_instantiable():
	assert_true(ClassDB.class_exists("CadenzaHumanoid"))
	assert_false(ClassDB.can_instantiate("CadenzaHumanoid"))
	expect_engine_error("cannot be instantiated")
	assert_null(ClassDB.instantiate("CadenzaHumanoid"))


func test_slider_property_round_trips_through_the_cpp_setter():
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	assert_almost_eq(modifier.get("expressiveness"), 1.0, 1e-9, "default from C++")
	modifier.set("expressiveness", 1.25)
	assert_almost_eq(modifier.get("expressiveness"), 1.25, 1e-9)
	modifier.set("expressiveness", 7.0)
	assert_almost_eq(
		modifier.get("expressiveness"), 2.0, 1e-9, "the C++ setter clamps to the slider range"
	)
	modifier.expressiveness = 0.5
	assert_almost_eq(
		modifier.get_expressiveness(), 0.5, 1e-9, "property and methods share one value"
	)


func test_property_list_has_range_hints_groups_and_subgroups():
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	var expressiveness := _property(modifier, "expressiveness")
	assert_eq(expressiveness.type, TYPE_FLOAT)
	assert_eq(expressiveness.hint, PROPERTY_HINT_RANGE)
	assert_eq(expressiveness.hint_string, "0,2,0.01")
	assert_ne(expressiveness.usage & PROPERTY_USAGE_STORAGE, 0, "saved in scenes")
	assert_eq(
		expressiveness.usage & PROPERTY_USAGE_EDITOR,
		0,
		"not in the inspector: influence scales one character"
	)
	var model := _property(modifier, "model")
	assert_eq(model.hint, PROPERTY_HINT_RESOURCE_TYPE)
	assert_eq(model.hint_string, "GestureModel")
	assert_eq(_group_of(modifier, "model"), ["Model", ""])
	assert_eq(_group_of(modifier, "source"), ["Source", ""])
	assert_eq(_group_of(modifier, "profile"), ["Gestures", ""])
	var profile := GestureProfile.new()
	assert_eq(_group_of(profile, "energy"), ["Style", ""])
	assert_eq(_group_of(profile, "mix_head"), ["Details", "Mix"])
	assert_eq(_group_of(profile, "breathing_depth_degrees"), ["Details", "Breathing"])
	assert_eq(
		_property(profile, "breathing_breaths_per_minute").hint_string,
		"4.000000,30.000000,0.001000",
		"no suffix: the name says the unit"
	)
	assert_eq(_property(profile, "Breathing").hint_string, "breathing_", "subgroup prefix")


func test_methods_have_typed_arguments_and_defaults():
	var build: Dictionary = {}
	for method in ClassDB.class_get_method_list("CadenzaHumanoid", true):
		if method.name == "build_skeleton":
			build = method
	assert_eq(build.args.size(), 2)
	assert_eq(build.args[0].name, "skeleton")
	assert_eq(build.args[0].type, TYPE_OBJECT)
	assert_eq(build.args[0].class_name, &"Skeleton3D")
	assert_eq(build.args[1].type, TYPE_FLOAT)
	assert_eq(build.default_args.size(), 1)
	assert_almost_eq(build.default_args[0], 1.75, 1e-6)
	assert_ne(build.flags & METHOD_FLAG_STATIC, 0)
	assert_eq(build.return.type, TYPE_INT)


func test_static_method_builds_bones_through_generated_skeleton_wrappers():
	var skeleton := autofree(Skeleton3D.new()) as Skeleton3D
	assert_eq(CadenzaHumanoid.build_skeleton(skeleton), 14)
	assert_eq(skeleton.get_bone_count(), 14)
	assert_eq(CadenzaHumanoid.build_skeleton(skeleton), 0, "existing bones are kept")
	assert_eq(Array(CadenzaHumanoid.joint_names()), JOINTS)
	var hand := skeleton.find_bone("LeftHand")
	assert_almost_eq(
		skeleton.get_bone_global_rest(hand).origin, Vector3(0.70, 1.40, 0.0), Vector3.ONE * 1e-5
	)
	assert_eq(skeleton.get_bone_pose(hand), skeleton.get_bone_rest(hand), "pose starts at rest")


func test_default_argument_is_used_when_omitted_and_overridden_when_given():
	var tall := autofree(_humanoid()) as Skeleton3D
	var short := autofree(_humanoid(0.875)) as Skeleton3D
	var head_tall := tall.get_bone_global_rest(tall.find_bone("Head")).origin.y
	var head_short := short.get_bone_global_rest(short.find_bone("Head")).origin.y
	assert_almost_eq(head_short * 2.0, head_tall, 1e-5)


func test_canonical_hierarchy_matches_godots_humanoid_profile():
	var profile := SkeletonProfileHumanoid.new()
	var skeleton := autofree(_humanoid()) as Skeleton3D
	for name in JOINTS:
		var in_profile := profile.find_bone(name)
		assert_true(in_profile >= 0, "%s is a SkeletonProfileHumanoid bone" % name)
		var bone := skeleton.find_bone(name)
		var parent := skeleton.get_bone_parent(bone)
		var parent_name := skeleton.get_bone_name(parent) if parent >= 0 else ""
		var profile_parent := String(profile.get_bone_parent(in_profile))
		assert_eq(parent_name, "" if name == "Hips" else profile_parent, "parent of %s" % name)


func test_invalid_arguments_report_an_error_and_change_nothing():
	var skeleton := autofree(Skeleton3D.new()) as Skeleton3D
	expect_engine_error("height must be between")
	assert_eq(CadenzaHumanoid.build_skeleton(skeleton, -1.0), 0)
	assert_eq(skeleton.get_bone_count(), 0)
	expect_engine_error("skeleton is null")
	assert_eq(CadenzaHumanoid.build_skeleton(null), 0)


func test_signal_is_declared_with_typed_arguments():
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	assert_true(modifier.has_signal("skeleton_bound"))
	var found: Dictionary = {}
	for signal_info in modifier.get_signal_list():
		if signal_info.name == "skeleton_bound":
			found = signal_info
	assert_eq(found.args.map(func(a): return a.name), ["mapped_bone_count", "missing_bones"])
	assert_eq(found.args.map(func(a): return a.type), [TYPE_INT, TYPE_PACKED_STRING_ARRAY])


func test_signal_is_emitted_with_its_arguments():
	var received: Array = []
	_bound_modifier(_humanoid(), received)
	await wait_frames(2)
	assert_eq(received.size(), 1, "bound once, not every frame")
	assert_eq(received[0][0], 14)
	assert_eq(received[0][1], PackedStringArray())


func test_missing_bones_are_named_in_the_signal_and_the_configuration_warnings():
	var skeleton := Skeleton3D.new()
	for name in JOINTS:
		if name != "Head" and name != "LeftHand":
			skeleton.add_bone(name)
	var received: Array = []
	var modifier := _bound_modifier(skeleton, received)
	await wait_frames(2)
	assert_eq(received.size(), 1)
	assert_eq(received[0][0], 12)
	assert_eq(received[0][1], PackedStringArray(["Head", "LeftHand"]))
	var warnings: PackedStringArray = modifier._get_configuration_warnings()
	assert_eq(warnings.size(), 2, "missing bones, and no source")
	assert_true("Head, LeftHand" in warnings[0], warnings[0])


func test_configuration_warning_without_a_skeleton_parent():
	var modifier := MusicGestureModifier3D.new()
	var parent := Node3D.new()
	parent.add_child(modifier)
	add_child_autofree(parent)
	var warnings: PackedStringArray = modifier._get_configuration_warnings()
	assert_eq(warnings.size(), 1)
	assert_true("child of a Skeleton3D" in warnings[0], warnings[0])


func test_process_modification_virtual_moves_the_chest_and_respects_influence():
	var skeleton := _humanoid()
	var modifier := MusicGestureModifier3D.new()
	var profile := GestureProfile.new()
	profile.breathing_depth_degrees = 10.0
	profile.breathing_breaths_per_minute = 30.0  # one breath in 2 s: the chest peaks at 1 s
	modifier.profile = profile
	skeleton.add_child(modifier)
	skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	add_child_autofree(skeleton)
	var chest := skeleton.find_bone("Chest")
	var angles: Array[float] = []
	# A modification is visible only until the frame ends: read it when the skeleton has updated.
	skeleton.skeleton_updated.connect(
		func(): angles.append(skeleton.get_bone_pose_rotation(chest).get_angle())
	)
	for i in 10:
		skeleton.advance(0.1)  # the modifiers run at the end of the frame, with this delta
		await wait_frames(1)
	assert_true(angles.size() >= 10, "updated every frame (%d)" % angles.size())
	# The chest takes 60 % of the breath (the upper chest the rest).
	assert_almost_eq(angles[-1], deg_to_rad(6.0), 1e-3, "peak depth at the peak of the breath")
	assert_true(angles[-6] < angles[-1], "the chest rises over the first half breath")
	modifier.influence = 0.5
	skeleton.advance(0.0)
	await wait_frames(1)
	assert_almost_eq(angles[-1], deg_to_rad(3.0), 1e-3, "the engine applies influence")


func test_moving_to_another_skeleton_binds_its_bones_again():
	var first := _humanoid()
	var second := Skeleton3D.new()
	second.add_bone("Hips")
	add_child_autofree(first)
	add_child_autofree(second)
	var received: Array = []
	var modifier := MusicGestureModifier3D.new()
	modifier.skeleton_bound.connect(func(count, missing): received.append([count, missing.size()]))
	first.add_child(modifier)
	await wait_frames(2)
	modifier.reparent(second)
	await wait_frames(2)
	assert_eq(received, [[14, 0], [1, 13]])


func test_bone_map_resource_property_maps_rig_names_to_canonical_joints():
	var skeleton := Skeleton3D.new()
	var bone_map := BoneMap.new()
	bone_map.profile = SkeletonProfileHumanoid.new()
	for name in JOINTS:
		skeleton.add_bone("rig_" + name)
		bone_map.set_skeleton_bone_name(name, "rig_" + name)
	var modifier := MusicGestureModifier3D.new()
	var property := _property(modifier, "bone_map")
	assert_eq(property.hint, PROPERTY_HINT_RESOURCE_TYPE)
	assert_eq(property.hint_string, "BoneMap")
	assert_eq(_group_of(modifier, "bone_map"), ["Body", ""])
	skeleton.add_child(modifier)
	add_child_autofree(skeleton)
	assert_eq(modifier.get_missing_bones().size(), 14, "no humanoid names on this rig")
	var received: Array = []
	modifier.skeleton_bound.connect(func(count, missing): received.append(count))
	modifier.bone_map = bone_map
	assert_eq(modifier.get_missing_bones(), PackedStringArray())
	var warnings: PackedStringArray = modifier._get_configuration_warnings()
	assert_eq(warnings.size(), 1, "every bone found: only the missing source is left")
	assert_true("No source" in warnings[0], warnings[0])
	await wait_frames(2)
	assert_eq(received, [14])
	assert_eq(modifier.bone_map, bone_map, "the getter returns the same resource")
	var references := bone_map.get_reference_count()
	modifier.bone_map = null
	assert_eq(bone_map.get_reference_count(), references - 1, "the modifier releases its reference")


func test_an_object_of_the_wrong_class_is_refused_not_reinterpreted():
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	var not_a_bone_map := Animation.new()
	expect_engine_error("set_bone_map")
	modifier.call("set_bone_map", not_a_bone_map)
	assert_null(modifier.bone_map, "the resource was not taken as a BoneMap")


func test_the_profile_property_is_a_gesture_profile() -> void:
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	var profile := _property(modifier, "profile")
	assert_eq(profile.type, TYPE_OBJECT)
	assert_eq(profile.hint, PROPERTY_HINT_RESOURCE_TYPE)
	assert_eq(profile.hint_string, "GestureProfile", "the inspector offers only GestureProfiles")
	assert_eq(profile.class_name, &"GestureProfile")
	assert_eq(_method("MusicGestureModifier3D", "get_profile").return.class_name, &"GestureProfile")
	var setter_arg: Dictionary = _method("MusicGestureModifier3D", "set_profile").args[0]
	assert_eq(setter_arg.class_name, &"GestureProfile")


func test_methods_name_the_cadenza_classes_they_return() -> void:
	assert_eq(_method("MusicGestureModifier3D", "start_bake").return.class_name, &"GestureBake")
	assert_eq(_method("MusicGestureModifier3D", "bake_animation").return.class_name, &"Animation")
	assert_eq(_method("GestureProfile", "preset").return.class_name, &"GestureProfile")
	var preset: GestureProfile = GestureProfile.preset("rhythmic")
	assert_true(preset is GestureProfile)


func test_typed_scripts_use_the_bake_and_the_profile() -> void:
	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton)
	var modifier := MusicGestureModifier3D.new()
	skeleton.add_child(modifier)
	add_child_autofree(skeleton)
	modifier.profile = GestureProfile.preset("normal")
	var profile: GestureProfile = modifier.profile
	assert_almost_eq(profile.head_bob_weight, GestureProfile.preset("normal").head_bob_weight, 1e-6)
	var bake: GestureBake = modifier.start_bake(ClickTrack.make(120.0, 1.0), 30)
	bake.finish()
	assert_true(bake.is_finished())
	assert_not_null(bake.get_animation())


func test_the_type_checker_accepts_the_right_classes() -> void:
	var body := (
		"\tvar bake: GestureBake = modifier.start_bake(music, 30)\n"
		+ "\tvar profile: GestureProfile = modifier.profile\n"
		+ '\tmodifier.profile = GestureProfile.preset("normal")\n'
		+ "\treturn [bake.get_progress(), profile.to_text()]\n"
	)
	assert_eq(_compile(body), OK)


func test_the_type_checker_refuses_the_wrong_classes() -> void:
	# Each would compile against the untyped API (RefCounted, Resource): a downcast is allowed.
	expect_engine_error(
		'value of type GestureBake to variable "wrong" with specified type Animation'
	)
	assert_eq(
		_compile("\tvar wrong: Animation = modifier.start_bake(music)\n\treturn wrong\n"),
		ERR_PARSE_ERROR
	)
	expect_engine_error(
		'value of type GestureProfile to variable "wrong" with specified type AudioStream'
	)
	assert_eq(
		_compile("\tvar wrong: AudioStream = modifier.profile\n\treturn wrong\n"), ERR_PARSE_ERROR
	)
	expect_engine_error(
		'Value of type "Animation" cannot be assigned to a variable of type "GestureProfile"'
	)
	assert_eq(_compile("\tmodifier.profile = Animation.new()\n"), ERR_PARSE_ERROR)


func test_a_resource_that_is_no_profile_is_refused() -> void:
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	var profile := GestureProfile.new()
	modifier.profile = profile
	expect_engine_error("set_profile")
	modifier.call("set_profile", Animation.new())
	assert_eq(modifier.profile, profile, "kept")


func test_boolean_properties_are_read_through_is_getters() -> void:
	var found := 0
	for cadenza_class in CLASSES:
		for property in ClassDB.class_get_property_list(cadenza_class, true):
			if property.type == TYPE_BOOL:
				found += 1
				var getter := ClassDB.class_get_property_getter(cadenza_class, property.name)
				assert_true(
					getter.begins_with("is_"), "%s.%s: %s" % [cadenza_class, property.name, getter]
				)
	assert_eq(found, 2, "midi_input and editor_preview")
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	modifier.midi_input = true
	assert_true(modifier.is_midi_input_enabled())
	modifier.editor_preview = false
	assert_false(modifier.is_editor_preview_enabled())


func test_bus_is_hidden_while_a_source_is_set() -> void:
	var modifier := autofree(MusicGestureModifier3D.new()) as MusicGestureModifier3D
	var changes := [0]
	modifier.property_list_changed.connect(func(): changes[0] += 1)
	modifier.bus = &"Music"
	assert_ne(_property(modifier, "bus").usage & PROPERTY_USAGE_EDITOR, 0, "shown without a source")
	modifier.source = NodePath("../Player")
	var hidden := _property(modifier, "bus")
	assert_eq(hidden.usage & PROPERTY_USAGE_EDITOR, 0, "hidden while a source is set")
	assert_ne(hidden.usage & PROPERTY_USAGE_STORAGE, 0, "still saved")
	assert_eq(modifier.bus, &"Music", "and kept")
	assert_eq(changes[0], 1, "the inspector is told")
	modifier.source = NodePath("../OtherPlayer")
	assert_eq(changes[0], 1, "another source: nothing to show or hide")
	modifier.source = NodePath()
	assert_ne(_property(modifier, "bus").usage & PROPERTY_USAGE_EDITOR, 0, "shown again")
	assert_eq(changes[0], 2)
	for other in ["source", "midi_input", "model", "profile"]:
		assert_ne(_property(modifier, other).usage & PROPERTY_USAGE_EDITOR, 0, other)
