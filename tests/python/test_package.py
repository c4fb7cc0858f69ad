"""tools/package.py: the zip tools/cadenza test made (build/package/cadenza-VERSION.zip), and how it
is written. Catches a package missing a platform's library or onnxruntime, the model, a plugin
file, the example scene or the music the build renders for it, or the licence; one that carries
editor leftovers or files outside addons/cadenza/; and a writer that leaves a half-written or
unchecked zip where the finished one belongs. (tests/python/test_example_scene.py plays the
example from it.)"""

import hashlib
import io
import re
import sys
import wave
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import package  # noqa: E402

ADDON = REPO / "godot_project" / "addons" / "cadenza"


@pytest.fixture(scope="module")
def names():
    path = REPO / "build" / "package" / f"cadenza-{package.version()}.zip"
    if not path.exists():
        pytest.fail(f"{path} is missing: tools/cadenza package writes it (tools/cadenza test does)")
    with zipfile.ZipFile(path) as archive:
        return {info.filename: archive.read(info) for info in archive.infolist()}


def test_the_version_is_plugin_cfgs():
    assert package.version() == (ADDON / "plugin.cfg").read_text().split('version="')[1].split('"')[0]


def test_every_platform_and_build_is_in_the_package(names):
    builds = package.binaries_by_build()
    assert set(builds) == {(platform, target) for platform in ("linux", "windows", "macos")
                           for target in ("template_debug", "template_release")}
    for files in builds.values():
        for file in files:
            assert f"addons/cadenza/{file.relative_to(ADDON).as_posix()}" in names
    binaries = {name.rsplit("/", 1)[1] for name in names if name.startswith("addons/cadenza/bin/")}
    assert binaries == {file.name for files in builds.values() for file in files}  # nothing else in bin/


def test_the_package_holds_the_addon_model_and_licences_only(names):
    assert all(name.startswith("addons/cadenza/") for name in names)
    assert not [name for name in names if name.endswith((".import", ".tmp"))]
    for name in ("cadenza.gdextension", "plugin.cfg", "plugin.gd", "bake_inspector.gd", "bake.gd", "README.md",
                 "icons/MusicGestureModifier3D.svg", "icons/GestureProfile.svg", "presets/normal.tres"):
        assert names[f"addons/cadenza/{name}"] == (ADDON / name).read_bytes(), name
    assert names["addons/cadenza/LICENSE"] == (REPO / "LICENSE").read_bytes()
    assert names["addons/cadenza/ASSETS.md"] == (REPO / "ASSETS.md").read_bytes()
    # The model itself, not the repository's link to it.
    model = names["addons/cadenza/models/default.onnx"]
    assert hashlib.sha256(model).digest() == hashlib.sha256((REPO / "models" / "default.onnx").read_bytes()).digest()


def test_the_package_holds_the_example_and_everything_its_scene_loads(names):
    examples = ADDON / "examples"
    for path in sorted(p for p in examples.rglob("*") if p.is_file() and p.suffix not in package.SKIPPED_SUFFIXES):
        assert names[f"addons/cadenza/{path.relative_to(ADDON).as_posix()}"] == path.read_bytes(), path
    for name in ("example.tscn", "example.gd", "mannequin_body.gd", "mixamo_bone_map.tres"):
        assert f"addons/cadenza/examples/{name}" in names, name
    # The rendered music, which git does not hold: the piece's opening as a WAV.
    with wave.open(io.BytesIO(names["addons/cadenza/examples/music/traumerei_opening.wav"])) as music:
        assert 20 <= music.getnframes() / music.getframerate() <= 35
    # Every resource the scene names is in the package: none from the demo or the repository.
    scene = names["addons/cadenza/examples/example.tscn"].decode()
    loaded = re.findall(r'^\[ext_resource [^\]]*path="res://([^"]+)"', scene, re.M)
    assert len(loaded) >= 6 and all(path.startswith("addons/cadenza/") for path in loaded), loaded
    assert [path for path in loaded if path not in names] == []


def test_the_example_without_its_rendered_music_is_not_packaged(monkeypatch):
    unrendered = ADDON / "examples" / "music" / "never_rendered.wav"
    monkeypatch.setattr(package, "GENERATED", [*package.GENERATED, unrendered])
    with pytest.raises(package.PackageError, match="missing from the build: .*never_rendered.wav"):
        package.contents({})


def small_contents(tmp_path):
    source = tmp_path / "a.txt"
    source.write_text("one")
    return {"addons/cadenza/a.txt": source}


def test_a_failing_check_leaves_the_previous_zip_and_no_partial_file(tmp_path, monkeypatch):
    destination = tmp_path / "cadenza-1.zip"
    destination.write_bytes(b"the previous package")
    monkeypatch.setattr(package.check_binaries, "main", lambda arguments: 1)
    with pytest.raises(package.PackageError, match="no package written"):
        package.write_zip(small_contents(tmp_path), destination)
    assert destination.read_bytes() == b"the previous package"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "cadenza-1.zip"]


def test_the_same_contents_give_the_same_bytes(tmp_path, monkeypatch):
    monkeypatch.setattr(package.check_binaries, "main", lambda arguments: 0)
    first, second = tmp_path / "first.zip", tmp_path / "second.zip"
    package.write_zip(small_contents(tmp_path), first)
    package.write_zip(small_contents(tmp_path), second)
    assert first.read_bytes() == second.read_bytes()
