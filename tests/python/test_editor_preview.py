"""The modifier's live preview in the Godot editor: a headless editor opens a scene with a humanoid,
a MusicGestureModifier3D and an AudioStreamPlayer, a probe plugin plays the player as a designer
would, and the Head must move while editor_preview is on and rest while it is off. The editor must
also leave the audio buses alone (a bus to listen to is only captured in the running game)."""

import json
import math
import os
import shutil
import subprocess

from conftest import REPO

GODOT = os.environ.get("GODOT", "godot")
FIXTURE = REPO / "tests" / "godot_fixtures" / "editor_preview"


def test_the_editor_previews_the_gestures_while_the_player_plays(tmp_path):
    project = tmp_path / "project"
    shutil.copytree(FIXTURE, project)
    shutil.copytree(REPO / "godot_project" / "addons" / "cadenza", project / "addons" / "cadenza")
    shutil.copy(REPO / "tests" / "godot" / "click_track.gd", project / "click_track.gd")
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
    preview, still = report["preview"], report["no_preview"]
    assert preview["updates"] > 20, report
    assert preview["max"] - preview["min"] > math.radians(0.5), f"the head moved in the editor: {report}"
    assert abs(report["tempo"] - 120.0) < 3.0, report
    # With editor_preview off the modifier leaves the pose alone, so the skeleton is not even updated.
    assert still["updates"] == 0 or still["max"] < 1e-6, f"editor_preview off: the rest pose: {report}"
    assert report["head_without_preview"] < 1e-6, report
    assert report["master_effects"] == 0, "the editor never adds a capture to a bus"
    assert report["warnings"] == [], report
    errors = [line for line in (run.stdout + run.stderr).splitlines() if line.startswith(("ERROR", "SCRIPT ERROR"))]
    assert errors == [], errors
