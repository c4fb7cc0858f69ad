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
