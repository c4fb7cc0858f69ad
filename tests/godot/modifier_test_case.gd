extends "../godot_runner/test_case.gd"
## What the MusicGestureModifier3D suites share: a humanoid rig with the modifier, and music the
## tests make (a click track as an AudioStreamWAV, analysed by the real feature engine).

const ClickTrack := preload("click_track.gd")
const BPM := 120.0
const SECONDS := 10.0

var _clicks: AudioStreamWAV


func before_all() -> void:
	_clicks = ClickTrack.make(BPM, SECONDS)


func _humanoid() -> Skeleton3D:
	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, 1.75)
	return skeleton


func _rigged(profile: GestureProfile = null) -> MusicGestureModifier3D:
	var skeleton := _humanoid()
	var modifier := MusicGestureModifier3D.new()
	modifier.profile = profile
	skeleton.add_child(modifier)
	add_child_autofree(skeleton)
	return modifier


## A profile with every gesture and breathing off, then `weights` turned on.
func _only(weights: Dictionary) -> GestureProfile:
	var profile := GestureProfile.new()
	for name in ["head_bob", "pulse", "sway", "lift", "pitch_follow", "phrase", "shrug"]:
		profile.set(name + "_weight", 0.0)
	profile.breathing_depth_degrees = 0.0
	for name in weights:
		profile.set(name, weights[name])
	return profile


func _track(animation: Animation, bone: String) -> int:
	for t in animation.get_track_count():
		if str(animation.track_get_path(t)).ends_with(":" + bone):
			if animation.track_get_type(t) == Animation.TYPE_ROTATION_3D:
				return t
	return -1


## Angle of each key of a rotation track away from the bone's rest rotation.
func _angles(animation: Animation, skeleton: Skeleton3D, bone: String) -> PackedFloat64Array:
	var track := _track(animation, bone)
	var rest := skeleton.get_bone_rest(skeleton.find_bone(bone)).basis.get_rotation_quaternion()
	var angles := PackedFloat64Array()
	for k in animation.track_get_key_count(track):
		var key: Quaternion = animation.track_get_key_value(track, k)
		angles.append((rest.inverse() * key).get_angle())
	return angles


func _motion(animation: Animation, skeleton: Skeleton3D) -> float:
	var total := 0.0
	for bone in ["Spine", "Chest", "Neck", "Head", "LeftShoulder", "RightShoulder"]:
		var angles := _angles(animation, skeleton, bone)
		for k in range(1, angles.size()):
			total += absf(angles[k] - angles[k - 1])
	return total


func _same_keys(first: Animation, second: Animation) -> bool:
	if first.get_track_count() != second.get_track_count():
		return false
	for t in first.get_track_count():
		if first.track_get_key_count(t) != second.track_get_key_count(t):
			return false
		for k in first.track_get_key_count(t):
			if first.track_get_key_value(t, k) != second.track_get_key_value(t, k):
				return false
	return true


func _test_model_path(name: String) -> String:
	return ProjectSettings.globalize_path("res://").path_join("../tests/unit/data/models/" + name)


## A test model as a GestureModel resource, loaded as a scene's ext_resource is.
func _test_model(name: String) -> GestureModel:
	return load(_test_model_path(name))
