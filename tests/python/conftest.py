"""What the pytest suites share: the cadenza-cli they test, how Wine runs the Windows programs, and
the demo's render."""

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# The one `tools/cadenza test` builds; CADENZA_CLI overrides it.
CLI = Path(os.environ.get("CADENZA_CLI", REPO / "build" / "template_debug" / "cadenza-cli"))
# Modules that need what only the full run makes (the package with every platform's libraries,
# the Windows build and Wine, the demo's render or export, the soak): `full`, which
# `tools/cadenza test --quick` leaves out.
FULL_MODULES = {"test_check_binaries", "test_demo_export", "test_example_scene", "test_extension_host",
                "test_install", "test_package", "test_portable_programs", "test_render_compare",
                "test_render_demo", "test_soak"}


def pytest_configure(config):
    config.addinivalue_line("markers", "full: needs the full run's package, Windows build, render or soak")


def pytest_collection_modifyitems(items):
    for item in items:
        if item.module.__name__.rsplit(".", 1)[-1] in FULL_MODULES:
            item.add_marker(pytest.mark.full)


@pytest.fixture(scope="session")
def cli():
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: build it with tools/cadenza build (tools/cadenza test does)")
    return CLI


def wine_environment():
    """Wine with its own prefix in build/ and without its debug chatter. Without the sanitizer
    runtimes `tools/cadenza test --asan` preloads for Godot: Wine is not a sanitized program, and
    under libasan it hangs (measured: unit_tests.exe past 600 s, "failed to deallocate")."""
    env = {key: value for key, value in os.environ.items() if key != "LD_PRELOAD"}
    return dict(env, WINEPREFIX=str(REPO / "build" / "wine"), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")


def render_demo(out, seconds, size, *options):
    """tools/render_demo.py's first `seconds` at `size` (w, h) with `options` into `out`; its stdout.
    In its own process group, killed whole on a timeout: a demo that never quits (a script error
    keeps the movie writer going) must not leave Godot rendering after the test."""
    command = [sys.executable, str(REPO / "tools" / "render_demo.py"), "--out", str(out), "--seconds", str(seconds),
               "--size", f"{size[0]}x{size[1]}", *options]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=900)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        stdout, stderr = process.communicate()
        pytest.fail(f"the render {list(options)} did not finish in 900 s:\n{stdout}{stderr}")
    assert process.returncode == 0, stdout + stderr
    return stdout


def complaints(output):
    """The lines of a Godot run that a user would see in red or yellow, and onnxruntime's "Schema
    error" lines, which Debian's build printed on every model load."""
    return [line for line in output.splitlines()
            if re.match(r"\s*(SCRIPT )?(ERROR|WARNING)", line) or "Schema error" in line]


def godot_quietly(project, *args):
    """Headless Godot on `project` (audio off), which must exit 0 and complain of nothing; its output."""
    proc = subprocess.run([os.environ.get("GODOT", "godot"), "--headless", "--audio-driver", "Dummy",
                           "--path", str(project), *args],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert proc.returncode == 0 and not complaints(proc.stdout), proc.stdout
    return proc.stdout
