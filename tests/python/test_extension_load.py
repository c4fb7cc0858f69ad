"""The extension as Godot loads it: silently, and with errors that point at the C++ source."""

import os
import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
GODOT = os.environ.get("GODOT", "godot")


def godot(*args, timeout=60):
    proc = subprocess.run(
        [GODOT, "--headless", "--path", str(REPO / "godot_project"), *args],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout,
    )
    return proc.returncode, proc.stdout


def test_loading_the_extension_prints_nothing_but_the_banner(tmp_path):
    script = tmp_path / "probe.gd"
    script.write_text('extends SceneTree\n\n\nfunc _init():\n\tprint(ClassDB.class_exists("MusicGestureModifier3D"))\n\tquit()\n')
    code, out = godot("-s", str(script))
    lines = [line for line in out.splitlines() if line.strip()]
    assert code == 0
    assert lines[0].startswith("Godot Engine v")
    assert lines[1:] == ["true"], out


def test_errors_name_the_cpp_function_file_and_line(tmp_path):
    script = tmp_path / "probe.gd"
    script.write_text("extends SceneTree\n\n\nfunc _init():\n\tCadenzaHumanoid.build_skeleton(null)\n\tquit()\n")
    code, out = godot("-s", str(script))
    assert "ERROR: CadenzaHumanoid.build_skeleton: skeleton is null." in out, out
    assert re.search(r"at: build_skeleton \(gdextension/nodes/cadenza_humanoid\.cpp:\d+\)", out), out
