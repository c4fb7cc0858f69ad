"""The portable programs where users' machines are: the Windows unit tests and cadenza-cli under
Wine, and the Linux cadenza-cli as the host system (outside the toolchain root) ran it
(tools/host_checks.py), each writing the features of the test audio (the demo's Träumerei) that the
Linux build writes here, within TOLERANCE.

The builds share every source and aubio's own FFT; what differs is the C runtime's maths (glibc's
libm of another version, Windows' UCRT), whose float rounding moves a value by far less than
TOLERANCE of its channel's spread. A build that computes anything differently (another FFT,
another frame clock, a channel out of order) moves whole channels far past it."""

import subprocess

import numpy as np
import pytest

from conftest import REPO, wine_environment

LINUX = REPO / "build" / "template_debug"
WINDOWS = REPO / "build" / "windows.template_debug"
TEST_AUDIO = REPO / "godot_project" / "demo" / "music" / "traumerei.wav"
HOST_FEATURES = REPO / "build" / "host_checks" / "features.npy"
# Largest difference allowed, relative to the channel's standard deviation over the piece.
TOLERANCE = 1e-3


def program(folder, name):
    path = folder / name
    if not path.exists():
        pytest.fail(f"{path} is missing: tools/cadenza test builds it (scons platform=windows for .exe)")
    return path


def features(command, out, env=None):
    proc = subprocess.run([*command, "features", str(TEST_AUDIO), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return np.load(out)


@pytest.fixture(scope="module")
def linux_features(tmp_path_factory):
    return features([str(program(LINUX, "cadenza-cli"))], tmp_path_factory.mktemp("linux") / "features.npy")


def assert_close(found, expected, who):
    assert found.shape == expected.shape, f"{who}: shape {found.shape}, Linux {expected.shape}"
    assert np.isfinite(found).all() == np.isfinite(expected).all()
    spread = np.maximum(expected.std(axis=0), 1e-6)
    worst = (np.abs(found - expected) / spread).max(axis=0)
    print(f"{who}: largest difference {worst.max():.2e} of a channel's spread (channel {int(worst.argmax())})")
    assert (worst <= TOLERANCE).all(), f"{who}: channels {np.flatnonzero(worst > TOLERANCE).tolist()} differ " \
        f"by up to {worst.max():.3g} of their spread"


def test_the_windows_unit_tests_pass_under_wine():
    proc = subprocess.run(["wine64", str(program(WINDOWS, "unit_tests.exe"))], cwd=REPO, capture_output=True,
                          text=True, timeout=600, env=wine_environment())
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "| 0 failed" in proc.stdout and "Status: SUCCESS!" in proc.stdout, proc.stdout[-2000:]


def test_the_windows_cli_under_wine_writes_the_linux_features(linux_features, tmp_path):
    found = features(["wine64", str(program(WINDOWS, "cadenza-cli.exe"))], tmp_path / "windows.npy", wine_environment())
    assert_close(found, linux_features, "Windows cadenza-cli under Wine")


def test_the_linux_cli_on_the_host_system_wrote_the_same_features(linux_features):
    if not HOST_FEATURES.exists():
        pytest.fail(f"{HOST_FEATURES} is missing: tools/cadenza test writes it on the host (tools/host_checks.py)")
    assert_close(np.load(HOST_FEATURES), linux_features, "Linux cadenza-cli on the host")
