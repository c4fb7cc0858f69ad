"""README.md's Install section, followed as a new user would: the package zip
(build/package/cadenza-VERSION.zip, tools/package.py) unzipped into an empty Godot project in a
folder outside the repository, the plugin enabled, the project imported by the real (headless)
Godot, then a scene of the README's first steps: a Skeleton3D with humanoid bones
(CadenzaHumanoid), an AudioStreamPlayer playing a click track, and a MusicGestureModifier3D with the
shipped model. With the music the bones must travel further than with the same scene silent, and
nothing may print an error or warning. Then that project is exported with Godot's default Linux
preset (no include filter), and the exported game must find the shipped model its scene refers to
and move with it. This is the only test that sees the addon
exactly as it ships: a file left out of the zip or the export, a library that needs something the
package lacks, or a model path that only works in this repository fails here."""

import configparser
import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import complaints, godot_quietly

from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]
SECONDS = 4.0

MAIN = """extends Node3D
## The README's first scene, built in code: a humanoid skeleton, music, the modifier.

@export var play_music := true
var _skeleton: Skeleton3D
var _last: Array[Quaternion] = []
var _travel := 0.0
var _elapsed := 0.0
var _quitting := false


func _ready() -> void:
	_skeleton = Skeleton3D.new()
	add_child(_skeleton)
	CadenzaHumanoid.build_skeleton(_skeleton, 1.75)
	var player := AudioStreamPlayer.new()
	player.name = "Music"
	player.stream = load("res://clicks.wav")
	add_child(player)
	var modifier := MusicGestureModifier3D.new()
	modifier.model = load("res://addons/cadenza/models/default.onnx")
	_skeleton.add_child(modifier)
	modifier.source = modifier.get_path_to(player)
	_skeleton.skeleton_updated.connect(_measure)
	if play_music:
		player.play()


func _measure() -> void:
	var poses: Array[Quaternion] = []
	for bone in _skeleton.get_bone_count():
		poses.append(_skeleton.get_bone_pose_rotation(bone))
	if _last.size() == poses.size():
		for bone in poses.size():
			_travel += rad_to_deg(_last[bone].angle_to(poses[bone]))
	_last = poses


func _process(delta: float) -> void:
	_elapsed += delta
	if _elapsed >= %(seconds)s and not _quitting:
		_quitting = true
		print("bones: %%d, travel: %%.3f degrees" %% [_skeleton.get_bone_count(), _travel])
		# Stopped, and given a moment, first: a playback still with the audio server when the engine
		# shuts down leaks (Godot 4.6), as the demo's quit() says too.
		$Music.stop()
		await get_tree().create_timer(0.2).timeout
		get_tree().quit()
"""

SCENE = """[gd_scene load_steps=2 format=3]

[ext_resource type="Script" path="res://main.gd" id="1"]

[node name="Main" type="Node3D"]
script = ExtResource("1")
play_music = %s
"""


EXPORTED_SCENE = """[gd_scene load_steps=5 format=3]

[ext_resource type="Script" path="res://exported.gd" id="main"]
[ext_resource type="Script" path="res://humanoid.gd" id="humanoid"]
[ext_resource type="GestureModel" path="res://addons/cadenza/models/default.onnx" id="model"]
[ext_resource type="AudioStream" path="res://clicks.wav" id="clicks"]

[node name="Main" type="Node3D"]
script = ExtResource("main")

[node name="Music" type="AudioStreamPlayer" parent="."]
stream = ExtResource("clicks")

[node name="Skeleton" type="Skeleton3D" parent="."]
script = ExtResource("humanoid")

[node name="Gestures" type="MusicGestureModifier3D" parent="Skeleton"]
source = NodePath("../../Music")
model = ExtResource("model")
"""

HUMANOID = """extends Skeleton3D


func _init() -> void:
	CadenzaHumanoid.build_skeleton(self, 1.75)
"""

# The exported game bakes its music with the model its scene names and again without one: the
# learned part must change the motion.
EXPORTED_MAIN = """extends Node3D


func _ready() -> void:
	var modifier: MusicGestureModifier3D = $Skeleton/Gestures
	var stream: AudioStream = $Music.stream
	var model := modifier.model
	var learned := modifier.bake_animation(stream, 30)
	modifier.model = null
	var procedural := modifier.bake_animation(stream, 30)
	print("model: %s, file: %s, learned changes the bones by %.4f degrees" % [
		model != null, FileAccess.file_exists("res://addons/cadenza/models/default.onnx"),
		_mean_difference(learned, procedural)])
	get_tree().quit()


func _mean_difference(first: Animation, second: Animation) -> float:
	var total := 0.0
	var count := 0
	for track in first.get_track_count():
		if first.track_get_type(track) != Animation.TYPE_ROTATION_3D:
			continue
		for key in first.track_get_key_count(track):
			var a: Quaternion = first.track_get_key_value(track, key)
			var b: Quaternion = second.track_get_key_value(track, key)
			total += rad_to_deg(a.angle_to(b))
			count += 1
	return total / maxi(count, 1)
"""

# Godot's default Linux preset as the editor's Export dialog makes it: everything the project's
# resources need, no include filter. The .onnx must get into the .pck because it is a resource.
EXPORT_PRESET = """[preset.0]

name="Linux"
platform="Linux"
runnable=true
export_filter="%(filter)s"
export_files=PackedStringArray(%(files)s)
include_filter=""
exclude_filter=""
export_path=""

[preset.0.options]

binary_format/embed_pck=false
binary_format/architecture="x86_64"
"""
# The learned part of the shipped model moves the bones by about 0.5 degrees on average over the
# click track; a game that lost the model differs by exactly 0.
LEARNED_MARGIN_DEGREES = 0.05


def package():
    config = configparser.ConfigParser()
    config.read(REPO / "godot_project" / "addons" / "cadenza" / "plugin.cfg")
    path = REPO / "build" / "package" / f"cadenza-{config['plugin']['version'].strip(chr(34))}.zip"
    if not path.exists():
        pytest.fail(f"{path} is missing: tools/cadenza package writes it (tools/cadenza test does)")
    return path


def write_clicks(path, bpm=120, seconds=SECONDS + 2, rate=44100):
    """20 ms decaying bursts on every beat, 16-bit mono."""
    since = np.arange(int(seconds * rate)) % int(60 / bpm * rate)
    write_wav(path, np.where(since < 882, 0.6 * np.exp(-since / 176.4) * np.sin(since * 1.7), 0.0), rate)


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    # A folder outside the repository, as a user's own project is.
    folder = tmp_path_factory.mktemp("my-game")
    assert REPO not in folder.parents
    (folder / "project.godot").write_text(
        'config_version=5\n\n[application]\n\nconfig/name="My game"\nrun/main_scene="res://main.tscn"\n'
        'config/features=PackedStringArray("4.6")\n\n'
        '[editor_plugins]\n\nenabled=PackedStringArray("res://addons/cadenza/plugin.cfg")\n')
    with zipfile.ZipFile(package()) as archive:
        archive.extractall(folder)
    # What the editor writes when it first finds the extension. A headless editor that has to find it
    # during its first scan crashes in Godot 4.6 (godotengine/godot#111048; the windowed editor
    # does not), so a headless first import needs it listed, as docs/DEVELOPING.md says.
    (folder / ".godot").mkdir()
    (folder / ".godot" / "extension_list.cfg").write_text("res://addons/cadenza/cadenza.gdextension\n")
    write_clicks(folder / "clicks.wav")
    (folder / "main.gd").write_text(MAIN % {"seconds": SECONDS})
    (folder / "main.tscn").write_text(SCENE % "true")
    (folder / "silent.tscn").write_text(SCENE % "false")
    (folder / "humanoid.gd").write_text(HUMANOID)
    (folder / "exported.gd").write_text(EXPORTED_MAIN)
    (folder / "exported.tscn").write_text(EXPORTED_SCENE)
    godot_quietly(folder, "--import")
    return folder


def travel(out):
    found = re.search(r"bones: (\d+), travel: ([0-9.]+) degrees", out)
    assert found, out
    return int(found[1]), float(found[2])


def test_the_unzipped_addon_imports_without_a_complaint(project):
    assert (project / "addons" / "cadenza" / "cadenza.gdextension").exists()
    assert "res://addons/cadenza/cadenza.gdextension" in (project / ".godot" / "extension_list.cfg").read_text()


def test_the_first_scene_moves_the_skeleton_to_the_music(project):
    bones, with_music = travel(godot_quietly(project, "res://main.tscn"))
    _, silent = travel(godot_quietly(project, "res://silent.tscn"))
    print(f"{bones} bones travelled {with_music:.1f} degrees in {SECONDS} s with music, {silent:.1f} silent")
    assert bones >= 14
    assert with_music > 1.5 * silent and with_music > 10.0


def test_a_scene_using_the_model_depends_on_its_file(project):
    """What Godot's "export selected scenes" filter follows to decide what a scene needs."""
    (project / "dependencies.gd").write_text(
        'extends SceneTree\n\n\nfunc _initialize() -> void:\n'
        '\tprint("dependencies: ", ResourceLoader.get_dependencies("res://exported.tscn"))\n\tquit()\n')
    out = godot_quietly(project, "-s", "res://dependencies.gd")
    assert re.search(r"dependencies: .*res://addons/cadenza/models/default\.onnx", out), out


def test_the_exported_game_finds_the_model_and_moves_with_it(project, tmp_path):
    (project / "export_presets.cfg").write_text(EXPORT_PRESET % {"filter": "all_resources", "files": ""})
    (project / "project.godot").write_text(
        (project / "project.godot").read_text().replace('run/main_scene="res://main.tscn"',
                                                        'run/main_scene="res://exported.tscn"'))
    try:
        game = tmp_path / "game" / "my-game.x86_64"
        game.parent.mkdir()
        godot_quietly(project, "--export-release", "Linux", str(game))
        assert (game.parent / "libcadenza.linux.template_release.x86_64.so").exists(), sorted(game.parent.iterdir())
        run = subprocess.run([str(game), "--headless", "--audio-driver", "Dummy"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, timeout=120)
    finally:
        (project / "project.godot").write_text(
            (project / "project.godot").read_text().replace('run/main_scene="res://exported.tscn"',
                                                            'run/main_scene="res://main.tscn"'))
        (project / "export_presets.cfg").unlink()
    found = re.search(r"model: (\w+), file: (\w+), learned changes the bones by ([0-9.]+) degrees", run.stdout)
    assert found, run.stdout
    print(f"the learned part changes the bones by {found[3]} degrees on average")
    assert found[1] == "true" and found[2] == "true", run.stdout
    assert float(found[3]) > LEARNED_MARGIN_DEGREES, run.stdout
    assert not complaints(run.stdout), run.stdout
