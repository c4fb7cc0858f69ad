extends Node3D
## Cadenza's demo: a pianist at a grand piano on a small lit stage, moved by a
## MusicGestureModifier3D to the music playing, to a MIDI keyboard, or to the computer keyboard,
## and a singer beside the piano, on another rig and preset, moved by the same music.
##
## Options, after `--` on Godot's command line (OS.get_cmdline_user_args()):
##     --music PATH           play this audio (.wav, .ogg, .mp3) or MIDI (.mid, played live) file
##     --no-ui                no designer panel (for stills and videos)
##     --no-gestures          the modifier off: the seated pose alone, for comparison
##     --thesis-view          spheres on the joints and sticks between them, not the mannequin
##     --overlay              show what the motion follows: the beat, the loudness, the preset
##                            (overlay.gd)
##     --seconds SECONDS      quit after SECONDS (for stills and videos: unlike Godot's own
##                            --quit-after, it stops the sound first, so nothing leaks at exit)
##     --render               for a video (tools/render_demo.py): no panel, quit when the piece ends
##     --bake PATH            first bake the gestures to the music into an Animation at PATH
##     --framing PATH         at the end, write where the joints were on screen (framing.gd)
##     --self-test[=SECONDS]  play SECONDS (default 5) headless, check the bones moved and no
##                            error was printed, print a verdict line, quit with 0 or 1
## Everything runs on the frame clock and the heard music position, so with --fixed-fps (and
## --write-movie) a run is the same every time.

const Tones := preload("tones.gd")
const SeatedPose := preload("seated_pose.gd")
const StandingPose := preload("standing_pose.gd")
const SelfTest := preload("self_test.gd")
const DesignerPanel := preload("designer_panel.gd")
const Framing := preload("framing.gd")
const Overlay := preload("overlay.gd")
const Bake := preload("res://addons/cadenza/bake.gd")
const BAKE_FPS := 30
const DEFAULT_MUSIC := "res://demo/music/traumerei.wav"
const MIDI_EXTENSIONS := ["mid", "midi"]
# The hands rest on these keys (F3 and C5: an open position around middle C).
const LEFT_HAND_KEY := 53
const RIGHT_HAND_KEY := 72
# Computer keys that play notes, as on a piano roll: the home row white, the row above black.
const KEY_NOTES := {
	KEY_A: 60,
	KEY_W: 61,
	KEY_S: 62,
	KEY_E: 63,
	KEY_D: 64,
	KEY_F: 65,
	KEY_T: 66,
	KEY_G: 67,
	KEY_Y: 68,
	KEY_H: 69,
	KEY_U: 70,
	KEY_J: 71,
	KEY_K: 72,
	KEY_O: 73,
	KEY_L: 74,
}
const KEY_VELOCITY := 100
## Notes from the computer keys come from no MIDI input (InputEvent.DEVICE_ID_EMULATION).
const COMPUTER_KEYS_DEVICE := -1
## After this long without a live note the recording the notes paused plays on: the demo performs
## the bundled piece whenever nobody plays.
const IDLE_RESUME_SECONDS := 8.0
## A window larger than the screen's usable area shrinks to this share of it (small laptop
## screens), and no smaller than WINDOW_MIN_SIZE.
const WINDOW_SCREEN_SHARE := 0.9
const WINDOW_MIN_SIZE := Vector2i(960, 540)

## What the command line asked for (see the class description); tests set it before _ready.
var options := parse_options(OS.get_cmdline_user_args())
## One line about the music, for the panel (what plays, or why the default did not).
var music_status := ""
## Octave shift of the computer keyboard (Z and X move it).
var octave := 0
## The preset the scene gave the character (its path).
var preset := ""
## The designer panel (res://demo/designer_panel.gd); null with --no-ui.
var panel: PanelContainer
## Plays an opened MIDI file live, note by note through Input as an instrument would: the modifier
## follows it as it follows a player, and each note sounds the keyboard's tone.
var midi_file := MidiFilePlayer.new()

var _tone_cache := {}
var _resume_timer := Timer.new()
var _framing: Node
var _notes_playback: AudioStreamPlaybackPolyphonic

@onready var skeleton: Skeleton3D = $Pianist/Skeleton
@onready var modifier: MusicGestureModifier3D = $Pianist/Skeleton/Gestures
## The second performer, a singer on a rig of other bone names, on the same music.
@onready var singer: Skeleton3D = $Singer/Skeleton
@onready var singer_modifier: MusicGestureModifier3D = $Singer/Skeleton/Gestures
@onready var music: AudioStreamPlayer = $Music
@onready var piano: Node3D = $Piano
@onready var _notes: AudioStreamPlayer = $Notes


static func parse_options(args: PackedStringArray) -> Dictionary:
	var parsed := {
		"music": "",
		"ui": true,
		"gestures": true,
		"thesis_view": false,
		"overlay": false,
		"seconds": 0.0,
		"render": false,
		"bake": "",
		"framing": "",
		"self_test": 0.0,
	}
	# Options with a value, given as "--name VALUE" or "--name=VALUE".
	var valued := {
		"--music": "music", "--seconds": "seconds", "--bake": "bake", "--framing": "framing"
	}
	var i := 0
	while i < args.size():
		var arg := args[i]
		var name := arg.get_slice("=", 0)
		if valued.has(name) and ("=" in arg or i + 1 < args.size()):
			var value := arg.trim_prefix(name + "=") if "=" in arg else args[i + 1]
			i += 0 if "=" in arg else 1
			var key: String = valued[name]
			parsed[key] = float(value) if parsed[key] is float else value
		elif arg == "--no-ui":
			parsed.ui = false
		elif arg == "--no-gestures":
			parsed.gestures = false
		elif arg == "--thesis-view":
			parsed.thesis_view = true
		elif arg == "--overlay":
			parsed.overlay = true
		elif arg == "--render":
			parsed.render = true
			parsed.ui = false
		elif arg == "--self-test" or arg.begins_with("--self-test="):
			parsed.self_test = float(arg.get_slice("=", 1)) if "=" in arg else 5.0
			parsed.ui = false
		elif arg.begins_with("--"):
			push_error("demo: unknown option %s (see res://demo/stage.gd)" % arg)
		i += 1
	return parsed


func _ready() -> void:
	get_tree().auto_accept_quit = false  # quit() first stops the sound
	_fit_window()
	_resume_timer.one_shot = true
	_resume_timer.wait_time = IDLE_RESUME_SECONDS
	_resume_timer.timeout.connect(_resume_after_playing)
	add_child(_resume_timer)
	# A copy: the sliders change this character's profile, not the shipped preset.
	preset = modifier.profile.resource_path
	modifier.profile = modifier.profile.duplicate()
	modifier.active = options.gestures
	singer_modifier.active = options.gestures
	add_child(midi_file)
	skeleton.thesis_view = options.thesis_view
	SeatedPose.apply(skeleton, _wrist_above(LEFT_HAND_KEY), _wrist_above(RIGHT_HAND_KEY))
	StandingPose.apply(singer, singer_modifier.bone_map)
	if options.self_test > 0.0:
		# The project's autoload, watching for errors since startup; a new one where there is none.
		var test := get_node_or_null("/root/CadenzaSelfTest")
		if test == null:
			test = SelfTest.new()
			add_child(test)
		test.run(self, options.self_test)
	if options.framing != "":
		_framing = Framing.new()
		add_child(_framing)
		_framing.watch($Camera, {"pianist": modifier, "singer": singer_modifier}, {"piano": piano})
	load_music(options.music if options.music != "" else DEFAULT_MUSIC)
	if options.bake != "" and Bake.bake_to_file(modifier, options.bake, BAKE_FPS, true) != OK:
		quit(1)  # the bake said why
		return
	if options.seconds > 0.0:
		get_tree().create_timer(options.seconds).timeout.connect(quit)
	if options.render:
		# The piece's length, not its end: the generated fallback loops.
		var length := (
			music.stream.get_length() if music.stream else midi_file.sequence.get_duration()
		)
		get_tree().create_timer(length).timeout.connect(quit)
	if options.overlay:
		var overlay := Overlay.new()
		add_child(overlay)
		overlay.setup(modifier, preset.get_file().get_basename())
	if options.ui:
		var layer := CanvasLayer.new()
		add_child(layer)
		panel = DesignerPanel.new()
		layer.add_child(panel)
		panel.setup(self)


## Fits the window to a screen smaller than the project's size, centred. Headless, in a movie
## (the render's frames keep their size) or where the window fits already, nothing changes.
func _fit_window() -> void:
	if DisplayServer.get_name() == "headless" or OS.has_feature("movie"):
		return
	var window := get_window()
	if window.mode != Window.MODE_WINDOWED:
		return
	var usable := DisplayServer.screen_get_usable_rect(window.current_screen)
	if usable.size.x <= 0 or usable.size.y <= 0:
		return
	if window.size.x <= usable.size.x and window.size.y <= usable.size.y:
		return
	window.min_size = WINDOW_MIN_SIZE.min(usable.size)
	var most := Vector2(usable.size) * WINDOW_SCREEN_SHARE
	var scale := minf(most.x / window.size.x, most.y / window.size.y)
	window.size = Vector2i(Vector2(window.size) * scale).max(window.min_size)
	window.position = usable.position + (usable.size - window.size) / 2


## Closes and opens the MIDI inputs again, so an instrument plugged in after the start is found.
func reopen_midi_inputs() -> void:
	OS.close_midi_inputs()
	OS.open_midi_inputs()


## Stops the sound, writes the framing if asked, and quits with `code`.
func quit(code := 0) -> void:
	music.stop()
	_notes.stop()
	if _framing and _framing.save(options.framing) != OK:
		code = 1
	# A playback still with the audio server when the engine shuts down leaks; give it time to go.
	await get_tree().create_timer(0.2).timeout
	get_tree().quit(code)


func _notification(what: int) -> void:
	if what == NOTIFICATION_WM_CLOSE_REQUEST:
		quit()


## Plays `path` (audio or MIDI) from the start. Falls back to a generated piece, saying why in
## music_status, when the default recording is missing; other files that cannot be read are
## reported as errors and leave the current music as it is.
func load_music(path: String) -> void:
	if path.get_extension().to_lower() in MIDI_EXTENSIONS:
		_play_midi_file(path)
		return
	var stream := _read_music(path)
	if stream == null and path == DEFAULT_MUSIC:
		stream = Tones.piece()
		music_status = "%s is missing: playing a generated piece instead" % DEFAULT_MUSIC
		print("demo: " + music_status)
	elif stream == null:
		music_status = "could not open %s (the Output panel says why)" % path.get_file()
		return
	else:
		music_status = "playing " + path.get_file()
	midi_file.stop()
	music.stream = stream
	music.play()


func _play_midi_file(path: String) -> void:
	if not FileAccess.file_exists(path):
		push_error("demo: cannot open %s: no such file" % path)
		music_status = "could not open %s (the Output panel says why)" % path.get_file()
		return
	midi_file.path = path
	if midi_file.sequence.get_event_count() == 0:
		music_status = "could not open %s (the Output panel says why)" % path.get_file()
		return
	music.stop()
	music.stream = null
	midi_file.play()
	music_status = "playing %s live, note by note" % path.get_file()


func _read_music(path: String) -> AudioStream:
	var extension := path.get_extension().to_lower()
	if path == DEFAULT_MUSIC:
		return load(path) if ResourceLoader.exists(path) else null
	if not FileAccess.file_exists(path):
		push_error("demo: cannot open %s: no such file" % path)
		return null
	var stream: AudioStream
	match extension:
		"wav":
			stream = AudioStreamWAV.load_from_file(path)
		"ogg":
			stream = AudioStreamOggVorbis.load_from_file(path)
		"mp3":
			stream = AudioStreamMP3.load_from_file(path)
		_:
			push_error("demo: %s is not an audio file (.wav, .ogg, .mp3)" % path)
	return stream


## Whether a recording or a MIDI file is playing.
func is_playing() -> bool:
	return music.playing or midi_file.playing


## The recording the live notes paused plays on once nobody has played for IDLE_RESUME_SECONDS.
func _resume_after_playing() -> void:
	if music.stream_paused:
		music.stream_paused = false


## Pauses the music, or resumes or starts it.
func play_pause() -> void:
	_resume_timer.stop()  # the player's own choice stands
	if music.stream == null and midi_file.sequence.get_event_count() > 0:
		if midi_file.playing:
			midi_file.stop()
		else:
			var at_end := midi_file.position >= midi_file.sequence.get_duration()
			midi_file.play(0.0 if at_end else midi_file.position)
		return
	if music.playing:
		music.stream_paused = true
	elif music.stream_paused:
		music.stream_paused = false
	else:
		music.play()


## A note played live, as a MIDI keyboard would send it: through Input, so it reaches the
## modifier by the same path as a real instrument.
func note_on(pitch: int, velocity := KEY_VELOCITY) -> void:
	MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_ON, pitch, velocity, COMPUTER_KEYS_DEVICE)


func note_off(pitch: int) -> void:
	MidiFilePlayer.send_note(MIDI_MESSAGE_NOTE_OFF, pitch, 0, COMPUTER_KEYS_DEVICE)


func _input(event: InputEvent) -> void:
	# Live notes, from an instrument or the computer keyboard, take over from the recording: the
	# modifier listens to MIDI whenever its player is not playing.
	var midi := event as InputEventMIDI
	if midi and midi.message == MIDI_MESSAGE_NOTE_ON and midi.velocity > 0:
		if music.playing:
			music.stream_paused = true
			_resume_timer.start()
		elif not _resume_timer.is_stopped():
			_resume_timer.start()  # still playing: the recording waits on
		if not _notes.playing:  # started at the first note: a run without notes leaves no voice
			_notes.play()
			_notes_playback = _notes.get_stream_playback()
		_notes_playback.play_stream(_tone(midi.pitch), 0.0, linear_to_db(midi.velocity / 127.0))


func _unhandled_key_input(event: InputEvent) -> void:
	var key := event as InputEventKey
	if key == null or key.echo:
		return
	if key.pressed and key.physical_keycode == KEY_Q and key.is_command_or_control_pressed():
		quit()
	elif key.pressed and key.physical_keycode in [KEY_Z, KEY_X]:
		octave = clampi(octave + (1 if key.physical_keycode == KEY_X else -1), -3, 3)
	elif KEY_NOTES.has(key.physical_keycode):
		var pitch: int = KEY_NOTES[key.physical_keycode] + 12 * octave
		if key.pressed:
			note_on(pitch)
		else:
			note_off(pitch)
	else:
		return
	get_viewport().set_input_as_handled()


func _tone(pitch: int) -> AudioStreamWAV:
	if not _tone_cache.has(pitch):
		_tone_cache[pitch] = Tones.note(pitch)
	return _tone_cache[pitch]


## Where a wrist goes to play `note`: a hand's length back from the key and a little above it.
func _wrist_above(note: int) -> Vector3:
	return piano.key_position(note) + Vector3(0.0, 0.05, -0.07)
