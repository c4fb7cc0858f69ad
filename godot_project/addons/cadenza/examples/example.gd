extends Node3D
## Cadenza's first scene: two mannequins moved by one piece of music, each by a
## MusicGestureModifier3D that names the `Music` player as its source. The left one's skeleton
## has SkeletonProfileHumanoid's bone names; the right one's is named as Mixamo names a rig
## ("mixamorig_Hips", with other rest axes), so its modifier finds the joints through a BoneMap
## (mixamo_bone_map.tres). Open the scene and play it (F6).

## How long a stopped playback takes to leave the audio server: one still there when the engine
## shuts down is reported as leaked (Godot 4.6), so closing the window stops the music first.
const STOP_SECONDS := 0.2

var _accepted_quit := true

@onready var _music: AudioStreamPlayer = $Music


func _ready() -> void:
	# An imported WAV does not loop unless its import settings say so: start it again at its end.
	_music.finished.connect(_music.play)
	_accepted_quit = get_tree().auto_accept_quit
	get_tree().auto_accept_quit = false


func _exit_tree() -> void:
	get_tree().auto_accept_quit = _accepted_quit


func _notification(what: int) -> void:
	if what == NOTIFICATION_WM_CLOSE_REQUEST:
		_music.stop()
		await get_tree().create_timer(STOP_SECONDS).timeout
		get_tree().quit()
