"""The demo exported as a standalone Linux build (tools/export_demo.py, `tools/cadenza export`),
run as a user would run it: its --self-test passes with the portable extension and the onnxruntime
exported beside it, and fails when the pianist does not move, an error is printed or the extension
is missing. These use Debian sid's template (--sid-template), which the root has already; the
portable templates take an hour to build, so `tools/cadenza check-demo` checks those on demand."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "build" / "demo-export-test"  # its own: tools/cadenza export writes build/export/PLATFORM
GAME = OUT / "cadenza-demo.x86_64"
EXTENSION = "libcadenza.linux.template_release.x86_64.so"
ONNXRUNTIME = "libonnxruntime.so.1.23.2"
VERDICT = "cadenza self-test: "
# What the portable extension may need: glibc's own libraries.
GLIBC = re.compile(r"^(libc|libm|libdl|libpthread|librt|ld-linux-x86-64)\.so")
ENGINE_PROBLEM = re.compile(r"^(SCRIPT )?(ERROR|WARNING): ", re.M)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    proc = subprocess.run([sys.executable, str(REPO / "tools" / "export_demo.py"), "--sid-template", "--out", str(OUT)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout
    # Started through a link elsewhere, as from a menu or ~/bin: the game still finds its folder.
    link = tmp_path_factory.mktemp("bin") / "cadenza-demo"
    link.symlink_to(GAME)
    return OUT, link


def self_test(game, *args, env=None):
    """Runs the game's self-test from another folder; (exit code, verdicts, output)."""
    proc = subprocess.run([str(game), "--headless", "--", *args], cwd="/", env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, errors="replace", timeout=120)
    verdicts = [line for line in proc.stdout.splitlines() if line.startswith(VERDICT)]
    return proc.returncode, verdicts, proc.stdout


def test_the_export_holds_the_game_the_extension_onnxruntime_and_the_model(exported):
    exported, _ = exported
    assert os.access(GAME, os.X_OK)
    assert (exported / EXTENSION).is_file() and (exported / ONNXRUNTIME).is_file()
    assert not list(exported.glob("*/*.so*")), "no folder of bundled system libraries"
    needed = re.findall(r"NEEDED\s+(\S+)", subprocess.check_output(["objdump", "-p", str(exported / EXTENSION)],
                                                                    text=True))
    assert needed and all(GLIBC.match(name) for name in needed), needed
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
    loaded = {Path(path).name: Path(path).parent for path in re.findall(r"calling init: (\S+)", out)}
    for wanted in (EXTENSION, ONNXRUNTIME):
        assert loaded.get(wanted) == exported, f"{wanted} was loaded from {loaded.get(wanted)}, not the export"


def test_the_self_test_fails_when_the_pianist_does_not_move(exported):
    code, verdicts, out = self_test(GAME, "--self-test=2", "--no-gestures")
    assert code == 1, out[-3000:]
    assert len(verdicts) == 1 and verdicts[0].startswith(VERDICT + "FAIL (0 of 14 joints moved"), verdicts


def test_the_self_test_fails_when_an_error_is_printed(exported):
    code, verdicts, _ = self_test(GAME, "--self-test=2", "--music", "/no/such/piece.wav")
    assert code == 1
    assert len(verdicts) == 1 and verdicts[0].startswith(VERDICT + "FAIL ("), verdicts
    assert "ERROR: demo: cannot open /no/such/piece.wav: no such file" in verdicts[0]


def test_the_self_test_says_so_when_the_extension_is_missing(exported, tmp_path):
    exported, _ = exported
    game = tmp_path / "game"
    shutil.copytree(exported, game, symlinks=True)
    (game / EXTENSION).unlink()
    code, verdicts, out = self_test(game / GAME.name, "--self-test=2")
    assert code == 1, out[-3000:]
    assert len(verdicts) == 1 and verdicts[0].startswith(
        VERDICT + "FAIL (the Cadenza extension did not load (no MusicGestureModifier3D class)"), verdicts


def test_the_self_test_checks_the_live_midi_path(exported):
    _, link = exported
    code, verdicts, out = self_test(link, "--self-test=2")
    assert code == 0, out[-3000:]
    heard = re.search(r"(\d+) of (\d+) live MIDI notes heard", verdicts[0])
    assert heard and int(heard[1]) * 2 >= int(heard[2]), verdicts
    assert "MIDI inputs: " in verdicts[0] and "model cadenza-" in verdicts[0], verdicts
