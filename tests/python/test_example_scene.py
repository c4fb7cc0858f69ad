"""The addon's example scene (addons/cadenza/examples/example.tscn), opened as a new user would: an
empty Godot project in a folder outside the repository holding only the addon as the package ships
it, imported by the real (headless) Godot, then the example played for a few seconds. Its two
characters (a mannequin on SkeletonProfileHumanoid's bone names, and one on Mixamo's names that its
modifier reaches through a BoneMap) must move more with the bundled music than with the same scene
playing silence, stand in the camera's view, and nothing may print an error or warning: not the
import, not the scene playing, not closing its window. A file the package leaves out (the rendered
music, a script, the bone map), a model or preset path that only works in this repository, or a
script that Godot warns about fails here.

The addon comes from build/package/cadenza-VERSION.zip when that is newer than every file it holds
(`tools/cadenza test` makes it before pytest), otherwise from the same files tools/package.py would
put in it, with this machine's build only."""

import re
import shutil
import sys
import zipfile
from pathlib import Path

import pytest
from conftest import godot_quietly

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import package  # noqa: E402

EXAMPLE = "res://addons/cadenza/examples/example.tscn"
HOST_BUILD = ("linux", "template_debug")
CHARACTERS = ("Mannequin", "MixamoCharacter")
# In silence a character still breathes, so it moves a little; with the music it must move this
# many times as much. Measured on this scene, five runs: 18 to 23 times (mannequin, `normal`
# preset) and 39 to 42 times (Mixamo rig, `exaggerated`); without a source, the music playing, 0.6
# to 0.7 and 1.0 times.
MUSIC_FACTOR = 5.0
# Degrees a second, each bone on average: below this a character would look still. Measured: 7.9 to
# 8.0 and 20.7 with the music, 0.34 to 0.44 and 0.50 to 0.53 in silence.
MIN_SPEED = 2.0
SECONDS = 5.0

MEASURE = """extends Node
## Plays the addon's example scene and measures how fast its characters' bones turn (their global
## poses, as the modifiers leave them). After `--`: music (as shipped), silence (the player plays a
## silent stream as long as the music) or no-source (the modifiers' sources unset).

const EXAMPLE := "%(example)s"
const CHARACTERS := %(characters)s
const WARMUP := 1.0
const SECONDS := %(seconds)s
const MIX_RATE := 44100
const FIGURES := "%%s: %%.3f degrees a second over %%d frames, %%d bones, %%d in view, body %%d vertices"
# A run that goes wrong (a script error stops _process short) still ends, with 1.
const GIVE_UP := WARMUP + SECONDS + 10.0

var _example: Node
var _last := {}
var _turned := {}
var _frames := {}
var _elapsed := 0.0
var _done := false


func _ready() -> void:
	get_tree().create_timer(GIVE_UP).timeout.connect(get_tree().quit.bind(1))
	var mode := "music"
	for arg in OS.get_cmdline_user_args():
		mode = arg.trim_prefix("--")
	_example = load(EXAMPLE).instantiate()
	var music: AudioStreamPlayer = _example.get_node("Music")
	if mode == "silence":
		music.stream = _silence(music.stream.get_length())
	add_child(_example)
	for character in CHARACTERS:
		var skeleton: Skeleton3D = _example.get_node(character + "/Skeleton3D")
		if mode == "no-source":
			skeleton.get_node("MusicGestureModifier3D").source = NodePath()
		_turned[character] = 0.0
		_frames[character] = 0
		skeleton.skeleton_updated.connect(_measure.bind(character, skeleton))
	print("mode: %%s, music playing: %%s" %% [mode, music.playing])


func _silence(seconds: float) -> AudioStreamWAV:
	var silent := AudioStreamWAV.new()
	silent.format = AudioStreamWAV.FORMAT_16_BITS
	silent.mix_rate = MIX_RATE
	var samples := PackedByteArray()
	samples.resize(int(seconds * MIX_RATE) * 2)  # zeros: 16-bit silence
	silent.data = samples
	return silent


func _measure(character: String, skeleton: Skeleton3D) -> void:
	var poses: Array[Quaternion] = []
	for bone in skeleton.get_bone_count():
		poses.append(skeleton.get_bone_global_pose(bone).basis.get_rotation_quaternion())
	if _elapsed >= WARMUP and _last.has(character):
		for bone in poses.size():
			_turned[character] += rad_to_deg(_last[character][bone].angle_to(poses[bone]))
		_frames[character] += 1
	_last[character] = poses


func _process(delta: float) -> void:
	_elapsed += delta
	if _done or _elapsed < WARMUP + SECONDS:
		return
	_done = true
	var camera := get_viewport().get_camera_3d()
	for character in CHARACTERS:
		var skeleton: Skeleton3D = _example.get_node(character + "/Skeleton3D")
		var body: MeshInstance3D = skeleton.get_node("Body")
		var in_view := 0
		for bone in skeleton.get_bone_count():
			var joint := skeleton.global_transform * skeleton.get_bone_global_pose(bone).origin
			in_view += 1 if camera.is_position_in_frustum(joint) else 0
		var figures := [
			character,
			_turned[character] / skeleton.get_bone_count() / SECONDS,
			_frames[character],
			skeleton.get_bone_count(),
			in_view,
			body.mesh.surface_get_array_len(0) if body.get_skin_reference() else 0,
		]
		print(FIGURES %% figures)
	for node in _example.find_children("*", "", true, false):
		if node.has_method("_get_configuration_warnings"):
			for warning in node._get_configuration_warnings():
				print("configuration warning: %%s: %%s" %% [_example.get_path_to(node), warning])
	# As the window's close button does: the example stops its music, then quits.
	get_tree().root.propagate_notification(NOTIFICATION_WM_CLOSE_REQUEST)
	if get_tree().auto_accept_quit:
		get_tree().quit()
""" % {"example": EXAMPLE, "characters": str(list(CHARACTERS)).replace("'", '"'), "seconds": SECONDS}

SCENE = """[gd_scene format=3]

[ext_resource type="Script" path="res://measure.gd" id="1"]

[node name="Measure" type="Node"]
script = ExtResource("1")
"""

# Prints the GDScript warnings that are on by default (level 1), which the editor shows in yellow
# when the scene runs from it but a headless run does not print at all.
WARNINGS = """extends SceneTree


func _initialize() -> void:
	for setting in ProjectSettings.get_property_list():
		var name: String = setting.name
		var level = ProjectSettings.get_setting(name)
		if name.begins_with("debug/gdscript/warnings/") and level is int and level == 1:
			print("warning setting: ", name.trim_prefix("debug/"))
	quit()
"""

LINE = re.compile(r"^(\w+): ([0-9.]+) degrees a second over (\d+) frames, (\d+) bones, (\d+) in view, "
                  r"body (\d+) vertices$", re.M)


def install_addon(folder):
    """The addon into `folder` as the package ships it; says where it came from."""
    builds = package.binaries_by_build()
    files = package.contents({HOST_BUILD: builds[HOST_BUILD]})
    zip_path = REPO / "build" / "package" / f"cadenza-{package.version()}.zip"
    if zip_path.exists() and zip_path.stat().st_mtime >= max(p.stat().st_mtime for p in files.values()):
        with zipfile.ZipFile(zip_path) as archive:
            archive.extractall(folder)
        return zip_path.name
    for name, source in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, folder / name)
    return "the package's files for this machine's build"


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    # A folder outside the repository, as a user's own project is.
    folder = tmp_path_factory.mktemp("empty-game")
    assert REPO not in folder.parents
    (folder / "project.godot").write_text(
        'config_version=5\n\n[application]\n\nconfig/name="Empty"\nrun/main_scene="res://measure.tscn"\n'
        'config/features=PackedStringArray("4.6")\n')
    print("the addon from", install_addon(folder))
    # What the editor writes when it first finds the extension: a headless editor that has to find
    # it during its first scan crashes in Godot 4.6 (godotengine/godot#111048; docs/DEVELOPING.md).
    (folder / ".godot").mkdir()
    (folder / ".godot" / "extension_list.cfg").write_text("res://addons/cadenza/cadenza.gdextension\n")
    (folder / "warnings.gd").write_text(WARNINGS)
    warned = re.findall(r"^warning setting: (\S+)$", godot_quietly(folder, "-s", "res://warnings.gd"), re.M)
    assert len(warned) > 10, "Godot's GDScript warnings are project settings"
    # Every such warning an error, so that a script of the example that Godot warns about fails to
    # load, which does print; and for the addon's scripts too, which Godot leaves out by default.
    with open(folder / "project.godot", "a") as settings:
        settings.write("\n[debug]\n\ngdscript/warnings/exclude_addons=false\n")
        settings.write("".join(f"{name}=2\n" for name in warned))
    (folder / "measure.gd").write_text(MEASURE)
    (folder / "measure.tscn").write_text(SCENE)
    godot_quietly(folder, "--import")
    return folder


@pytest.fixture(scope="module")
def speeds(project):
    """{mode: ({character: (degrees a second, frames, bones, in view, vertices)}, output)}."""
    runs = {}
    for mode in ("music", "silence", "no-source"):
        out = godot_quietly(project, "--max-fps", "60", "res://measure.tscn", "--", f"--{mode}")
        figures = {m[1]: (float(m[2]), *map(int, m.groups()[2:])) for m in LINE.finditer(out)}
        assert set(figures) == set(CHARACTERS), out
        runs[mode] = figures, out
    return runs


def test_the_example_ships_and_imports_into_an_empty_project(project):
    examples = project / "addons" / "cadenza" / "examples"
    assert (examples / "example.tscn").is_file()
    assert (examples / "music" / "traumerei_opening.wav.import").is_file(), "Godot imported the music"
    # Nothing of this repository's project: only the addon, and this test's own scene.
    assert {p.name for p in project.iterdir() if p.suffix != ".uid"} == {
        ".godot", "addons", "project.godot", "measure.gd", "measure.tscn", "warnings.gd"}
    assert [p.name for p in (project / "addons").iterdir()] == ["cadenza"]


def test_both_characters_move_more_with_the_music_than_in_silence(speeds):
    music, out = speeds["music"]
    silence, _ = speeds["silence"]
    for character in CHARACTERS:
        speed, frames, bones, in_view, vertices = music[character]
        print(f"{character}: {speed:.2f} degrees a second with the music, {silence[character][0]:.2f} in silence "
              f"({speed / silence[character][0]:.1f} times), {frames} frames, {in_view} of {bones} joints in view")
        assert frames >= SECONDS * 30, "it played at a frame rate that shows motion"
        assert bones >= 22 and in_view == bones, "the whole body in the camera's view"
        assert vertices > 0, "a body skinned to the skeleton"
        assert speed > MIN_SPEED and speed > MUSIC_FACTOR * silence[character][0], (character, speed, silence)
    assert "music playing: true" in out
    assert "configuration warning" not in out, out


def test_the_measure_tells_characters_that_do_not_hear_the_music(speeds):
    # The sources unset, the music still playing: the characters only breathe, which the measure
    # must tell from moving to the music, and each modifier says why.
    deaf, out = speeds["no-source"]
    silence, _ = speeds["silence"]
    for character in CHARACTERS:
        print(f"{character}: {deaf[character][0]:.2f} degrees a second without a source")
        assert deaf[character][0] < MUSIC_FACTOR * silence[character][0], (character, deaf, silence)
        assert f"configuration warning: {character}/Skeleton3D/MusicGestureModifier3D: " in out, out
