"""The Preset picker on the modifier's inspector, in the Godot editor: a headless editor opens a
scene whose modifier uses the shipped normal.tres itself, and a probe plugin works the inspector as
a designer would. The picker must sit above the profile, say that the profile is a shared file,
and give the character a copy of its own: one undoable step, saved inside the scene, the shipped
preset files untouched. Undoing a Style macro moved in the inspector puts back every detail it
wrote as it was (addons/cadenza/plugin.gd's undo hook)."""

import json
import os
import shutil
import subprocess

import pytest

from conftest import REPO

GODOT = os.environ.get("GODOT", "godot")
FIXTURE = REPO / "tests" / "godot_fixtures" / "preset_picker"


def test_the_preset_picker_gives_the_character_its_own_copy(tmp_path):
    project = tmp_path / "project"
    shutil.copytree(FIXTURE, project)
    shutil.copytree(REPO / "godot_project" / "addons" / "cadenza", project / "addons" / "cadenza")
    presets = {p.name: p.read_bytes() for p in (project / "addons" / "cadenza" / "presets").glob("*.tres")}
    # Loads the extension at startup: Godot 4.6 crashes on a first headless scan that discovers one.
    (project / ".godot").mkdir()
    (project / ".godot" / "extension_list.cfg").write_text("res://addons/cadenza/cadenza.gdextension\n")
    out = tmp_path / "probe.json"
    run = subprocess.run(
        [GODOT, "--headless", "--editor", "--audio-driver", "Dummy", "--path", str(project)],
        env={**os.environ, "CADENZA_PROBE_OUT": str(out)},
        capture_output=True, text=True, timeout=180,
    )
    assert out.exists(), f"the probe wrote nothing (exit {run.returncode}):\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}"
    report = json.loads(out.read_text())
    assert report["picker"], "the modifier's inspector shows the Preset picker"
    assert report["above_profile"], report
    assert report["shared_note"], "it says the profile is the shipped file itself"
    assert report["copy_path"] == "", "the chosen preset is a copy embedded in the scene"
    assert report["copy_is_the_preset"], report
    assert not report["note_after"], report
    assert report["file_unchanged"], "editing the copy leaves the shipped preset alone"
    assert report["undone"] == "res://addons/cadenza/presets/normal.tres", report
    assert report["redone"], report
    assert report["macro_moved"] == pytest.approx([0.9, 0.76]), "the macro writes the beat's weights"
    assert report["macro_undone"] == pytest.approx([0.5, 1.7]), "one undo puts back the weight as tuned"
    assert report["saved_embedded"] and not report["saved_refers_to_presets"], report
    assert {p.name: p.read_bytes() for p in (project / "addons" / "cadenza" / "presets").glob("*.tres")} == presets
    errors = [line for line in (run.stdout + run.stderr).splitlines() if line.startswith(("ERROR", "SCRIPT ERROR"))]
    assert errors == [], errors
