"""The demo exported as a standalone Linux build (tools/export_demo.py, `tools/cadenza export`),
run as a user would run it: its --self-test passes on the native libraries exported beside it, and
fails when the pianist does not move or an error is printed."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "build" / "export"
GAME = OUT / "cadenza-demo"  # the launcher
VERDICT = "cadenza self-test: "
# Libraries the extension needs that Godot does not load itself (onnxruntime is opened by soname).
LOADED = ("libaubio.so", "libfftw3f.so", "libavutil.so", "libonnxruntime.so")
ENGINE_PROBLEM = re.compile(r"^(SCRIPT )?(ERROR|WARNING): ", re.M)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    proc = subprocess.run([sys.executable, str(REPO / "tools" / "export_demo.py"), "--out", str(OUT)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout
    # Started through a link elsewhere, as from a menu or ~/bin: the launcher still finds its folder.
    link = tmp_path_factory.mktemp("bin") / "cadenza-demo"
    link.symlink_to(GAME)
    return OUT, link


def self_test(game, *args, env=None):
    """Runs the game's self-test from another folder; (exit code, verdicts, output)."""
    proc = subprocess.run([str(game), "--headless", "--", *args], cwd="/", env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, errors="replace", timeout=120)
    verdicts = [line for line in proc.stdout.splitlines() if line.startswith(VERDICT)]
    return proc.returncode, verdicts, proc.stdout


def test_the_export_holds_the_game_the_extension_and_the_model(exported):
    exported, _ = exported
    assert os.access(GAME, os.X_OK) and os.access(exported / "cadenza-demo.x86_64", os.X_OK)
    assert (exported / "libcadenza.linux.template_release.x86_64.so").is_file()
    bundled = {p.name for p in (exported / "cadenza_libs").iterdir()}
    for wanted in LOADED:
        assert any(name.startswith(wanted) for name in bundled), wanted
    # Not embedded (see export_presets.cfg): the model file is packed into the .pck.
    assert b"addons/cadenza/models/default.onnx" in (exported / "cadenza-demo.pck").read_bytes()


def test_the_self_test_passes_on_the_libraries_beside_the_game(exported):
    exported, link = exported
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    env["LD_DEBUG"] = "libs"  # the loader says where each library it initialises came from
    code, verdicts, out = self_test(link, "--self-test=3", env=env)
    assert code == 0, out[-3000:]
    assert len(verdicts) == 1 and verdicts[0].startswith(VERDICT + "PASS ("), verdicts
    assert not ENGINE_PROBLEM.search(out), ENGINE_PROBLEM.findall(out)
    bundled = {p.name for p in (exported / "cadenza_libs").iterdir()}
    loaded = {Path(path).name: Path(path).parent
              for path in re.findall(r"calling init: (\S+)", out) if Path(path).name in bundled}
    for wanted in LOADED:
        assert any(name.startswith(wanted) for name in loaded), f"{wanted} was not loaded"
    elsewhere = {name: str(folder) for name, folder in loaded.items() if folder != exported / "cadenza_libs"}
    assert not elsewhere, f"bundled libraries loaded from elsewhere: {elsewhere}"


def test_the_self_test_fails_when_the_pianist_does_not_move(exported):
    code, verdicts, out = self_test(GAME, "--self-test=2", "--no-gestures")
    assert code == 1, out[-3000:]
    assert len(verdicts) == 1 and verdicts[0].startswith(VERDICT + "FAIL (0 of 14 joints moved"), verdicts


def test_the_self_test_fails_when_an_error_is_printed(exported):
    code, verdicts, _ = self_test(GAME, "--self-test=2", "--music", "/no/such/piece.wav")
    assert code == 1
    assert len(verdicts) == 1 and verdicts[0].startswith(VERDICT + "FAIL ("), verdicts
    assert "error: demo: cannot open /no/such/piece.wav: no such file" in verdicts[0]
