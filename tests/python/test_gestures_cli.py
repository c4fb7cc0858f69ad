"""The gestures CLI end to end: `cadenza-cli gestures IN --out OUT.csv` on audio made here, through
the real feature engine and the procedural gesture engine."""

import csv
import subprocess

import numpy as np
import pytest

from training.skeleton import JOINTS  # the canonical joints, checked against the C++ table
from training.wav import write_wav


@pytest.fixture(scope="module")
def clicks(tmp_path_factory):
    """12 s of clicks at 120 BPM over a faint noise floor, 16-bit mono at 44.1 kHz."""
    sr, seconds = 44100, 12.0
    rng = np.random.default_rng(1)
    t = np.arange(int(sr * seconds)) / sr
    since = np.mod(t, 0.5)
    audio = (np.where(since < 0.02, 0.6 * np.exp(-since / 0.004), 0.0) + 0.001) * rng.standard_normal(t.size)
    path = tmp_path_factory.mktemp("audio") / "clicks.wav"
    write_wav(path, audio, sr)
    return path


def gestures(cli, audio, out, *args):
    result = subprocess.run([str(cli), "gestures", str(audio), "--out", str(out), "--quiet", *map(str, args)],
                            capture_output=True, text=True, timeout=120)
    return result


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=np.float64)


def test_columns_and_frames(cli, clicks, tmp_path):
    out = tmp_path / "g.csv"
    result = gestures(cli, clicks, out)
    assert result.returncode == 0, result.stderr
    header, data = read(out)
    expected = ["time", "beat", "rms", "loudness_db"] + [f"{j}_{a}" for j in JOINTS for a in "xyz"] + \
        ["root_x", "root_y", "root_z"]
    assert header == expected
    assert abs(len(data) - 1200) <= 2
    assert np.all(np.isfinite(data))
    np.testing.assert_allclose(np.diff(data[:, 0]), 0.01, atol=1e-6)


def test_head_nods_on_the_beat(cli, clicks, tmp_path):
    """Head pitch has its strongest rhythm at the beat rate, 2 Hz, once the clock has locked."""
    out = tmp_path / "g.csv"
    assert gestures(cli, clicks, out).returncode == 0
    header, data = read(out)
    head = data[400:, header.index("Head_x")]
    spectrum = np.abs(np.fft.rfft(head - head.mean()))
    freqs = np.fft.rfftfreq(head.size, 0.01)
    assert freqs[np.argmax(spectrum[1:]) + 1] == pytest.approx(2.0, abs=0.1)
    assert head.max() - head.min() > 1.0  # degrees


def test_presets_order_the_motion(cli, clicks, tmp_path):
    def motion(preset):
        out = tmp_path / f"{preset}.csv"
        assert gestures(cli, clicks, out, "--profile", preset).returncode == 0
        header, data = read(out)
        angles = data[:, 4:4 + 3 * len(JOINTS)]
        return np.abs(np.diff(angles, axis=0)).sum()
    assert motion("still") * 1.5 < motion("normal") < motion("exaggerated") / 1.3


def test_profile_file(cli, clicks, tmp_path):
    profile = tmp_path / "nobob.txt"
    profile.write_text("version = 1\nhead_bob.weight = 0\npitch_follow.weight = 0\nlift.weight = 0\n"
                       "phrase.weight = 0\nsway.weight = 0\nshrug.weight = 0\npulse.weight = 0\nbreathing.depth_degrees = 0\n")
    out = tmp_path / "still.csv"
    result = gestures(cli, clicks, out, "--profile", profile)
    assert result.returncode == 0, result.stderr
    _, data = read(out)
    assert np.all(data[:, 4:] == 0.0)


def test_bad_profiles_are_refused_and_write_nothing(cli, clicks, tmp_path):
    broken = tmp_path / "broken.txt"
    broken.write_text("version = 1\nhead_bob.depth_degrees = 99\n")
    out = tmp_path / "never.csv"
    result = gestures(cli, clicks, out, "--profile", broken)
    assert result.returncode == 1
    assert "line 2: head_bob.depth_degrees = 99 is outside 0..20" in result.stderr
    result = gestures(cli, clicks, out, "--profile", "wobbly")
    assert result.returncode == 1
    assert "'wobbly' is neither a preset" in result.stderr
    assert not out.exists() and not (tmp_path / "never.csv.partial").exists()
