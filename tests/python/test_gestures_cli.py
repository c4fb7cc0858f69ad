"""The gestures CLI end to end: `cadenza-cli gestures IN --out OUT.csv` on audio made here, through
the real feature engine, the gesture engine and the shipped model, stepped as the node steps them;
and what it writes equals the node's bake of the same music."""

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest

from training.coupling import node_motion
from training.skeleton import JOINTS, rest_positions  # the canonical joints, checked against the C++ table
from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]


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
    result = gestures(cli, clicks, out, "--profile", profile, "--no-model")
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


def positions(cli, music, out, *args):
    result = subprocess.run([str(cli), "gestures", str(music), "--positions", str(out), "--quiet", *map(str, args)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return np.load(out).reshape(-1, 14, 3)


# The command line is the node's bake: the same stepper and timing, the model in step in both, the
# positions composed on the same canonical skeleton. What differs is how the audio reaches the
# feature engine: this file read at its own rate here, Godot's playback of the AudioStreamWAV mixed
# through its resampler there. Measured: the first 0.5 s (before the first click is heard) agree to
# 1.2e-7 m, float rounding of the composing; after it the features' small differences give at most
# 9e-5 m (0.09 mm), with the model and without it, on bones a metre long.
CLI_BAKE_METRES = 5e-4


@pytest.mark.parametrize("model", ["shipped", "none"])
def test_the_command_line_writes_the_joints_of_the_nodes_bake(cli, clicks, tmp_path, model):
    ours = positions(cli, clicks, tmp_path / "cli.npy", "--rate", 30, *(["--no-model"] if model == "none" else []))
    baked = node_motion(clicks, fps=30, model="none" if model == "none" else None)
    assert ours.shape == baked.shape == (int(12.0 * 30) + 1, 14, 3)
    apart = np.abs(ours - baked).max()
    print(f"cadenza-cli gestures vs the node's bake ({model} model): {apart:.3g} m apart at most")
    assert apart <= CLI_BAKE_METRES
    np.testing.assert_allclose(ours[0], rest_positions().reshape(14, 3), atol=1e-3)  # nothing heard yet
    assert np.abs(np.diff(ours, axis=0)).max() > 1e-3  # and then it moves


def test_rotations_and_positions_are_one_motion_at_any_rate(cli, clicks, tmp_path):
    # One pose every feature frame (the default) with the rotations beside it, and one every 1/33 s:
    # the same poses at the times they share, 0, 1, 2, ... s.
    every = positions(cli, clicks, tmp_path / "100.npy", "--out", tmp_path / "g.csv")
    thirds = positions(cli, clicks, tmp_path / "33.npy", "--rate", 33)
    header, data = read(tmp_path / "g.csv")
    assert len(data) == len(every) == 1201 and len(thirds) == int(12.0 * 33) + 1
    np.testing.assert_array_equal(every[::100], thirds[::33])
    head = data[:, header.index("Head_x")]
    assert head.max() - head.min() > 1.0  # degrees: the rotations are of that motion


def test_the_model_options(cli, clicks, tmp_path):
    out = tmp_path / "g.csv"
    loud = subprocess.run([str(cli), "gestures", str(clicks), "--out", str(out)], capture_output=True, text=True)
    assert loud.returncode == 0 and "with the model" in loud.stderr, loud.stderr
    with_default = read(out)[1]
    other = gestures(cli, clicks, out, "--model", REPO / "models" / "thesis-lstm64-pbr.onnx")
    assert other.returncode == 0, other.stderr
    assert not np.array_equal(read(out)[1], with_default)
    assert gestures(cli, clicks, out, "--no-model").returncode == 0
    assert not np.array_equal(read(out)[1], with_default)
    refused = gestures(cli, clicks, tmp_path / "never.csv", "--model", tmp_path / "missing.onnx")
    assert refused.returncode == 1 and "--no-model for the procedural gestures alone" in refused.stderr
    both = gestures(cli, clicks, tmp_path / "never.csv", "--model", REPO / "models" / "default.onnx", "--no-model")
    assert both.returncode == 2 and "one or the other" in both.stderr
    slower = gestures(cli, clicks, tmp_path / "never.csv", "--fps", 50)
    assert slower.returncode == 1 and "steps at 100 frames/s" in slower.stderr
    assert not (tmp_path / "never.csv").exists()


@pytest.mark.parametrize("args, says", [
    ([], "gestures needs IN and --out OUT.csv or --positions OUT.npy"),
    (["--out"], "--out needs a path"),
    (["--out", "g.csv", "--rate", "0"], "--rate needs a whole number from 1 to 1000"),
    (["--out", "g.csv", "--format", "csv"], "unknown option --format for gestures"),
    (["--out", "g.csv", "IN.wav"], "gestures takes 1 input, not more"),
])
def test_bad_options_exit_2_with_the_usage(cli, clicks, tmp_path, args, says):
    proc = subprocess.run([str(cli), "gestures", str(clicks), *args], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith(f"cadenza-cli: {says}\n"), proc.stderr
    assert "usage: cadenza-cli gestures IN" in proc.stderr
