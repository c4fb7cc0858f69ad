"""The features CLI end to end: `cadenza-cli features IN --out OUT` on audio made here.

The CLI is the one `tools/cadenza test` builds (build/template_debug/cadenza-cli; CADENZA_CLI overrides
it). Audio is written with training/wav.py; nothing is fetched.
"""

import csv
import json
import math
import os
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]
CHANNELS = 49
HOP = {22050: 256, 44100: 512, 48000: 512}  # the power of two nearest 11.6 ms
HALFBAND_TAPS = 47  # the length of the filter that halves the rate from 40 kHz up


def run(cli, *args, cwd=None):
    return subprocess.run([str(cli), *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=120)


def wav_file(path, samples, sr):
    """The 16-bit WAV of `samples` at `path`, for the CLI to read."""
    write_wav(path, samples, sr)
    return path


def write_float_wav(path, samples, sr):
    """Mono IEEE-float WAV (format 3), which `wave` cannot write; lets NaN and Inf through."""
    body = np.asarray(samples, dtype="<f4").tobytes()
    fmt = struct.pack("<HHIIHHH", 3, 1, sr, sr * 4, 4, 32, 0)
    fact = struct.pack("<I", len(samples))
    chunks = (b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"fact" + struct.pack("<I", 4) + fact +
              b"data" + struct.pack("<I", len(body)) + body)
    Path(path).write_bytes(b"RIFF" + struct.pack("<I", 4 + len(chunks)) + b"WAVE" + chunks)
    return path


def tone(sr, seconds=None, n=None, freq=440.0, amplitude=0.5):
    n = n if n is not None else int(round(seconds * sr))
    return amplitude * np.sin(2 * np.pi * freq * np.arange(n) / sr)


def features(cli, wav, out, *options):
    proc = run(cli, "features", wav, "--out", out, "--quiet", *options)
    assert proc.returncode == 0, proc.stderr
    values = np.load(out)
    schema = json.loads(Path(out).with_name(Path(out).stem + ".schema.json").read_text())
    return values, schema, {c["name"]: c["index"] for c in schema["channels"]}


def expected_frames(n_samples, sr, fps):
    """Frame k stands for instant k/fps and needs the samples before ceil(k*sr/fps): frames 0..floor(n*fps/sr)."""
    return n_samples * fps // sr + 1


# ---------------------------------------------------------------------------------------------
# a tone: shape, schema, pitch, level


def test_a_tone_gives_every_channel_a_frame_per_hundredth_and_a_consistent_schema(cli, tmp_path):
    sr, n = 44100, 103414  # 2.345 s
    wav = wav_file(tmp_path / "tone.wav", tone(sr, n=n), sr)
    values, schema, col = features(cli, wav, tmp_path / "tone.npy")

    frames = expected_frames(n, sr, 100)
    assert frames == 235
    assert values.dtype == np.float32 and values.shape == (frames, CHANNELS)
    assert np.isfinite(values).all()

    assert isinstance(schema["schema_version"], int) and schema["schema_version"] >= 1
    assert schema["frame_rate"] == 100 and schema["sample_rate"] == sr and schema["frames"] == frames
    assert schema["delta"] == "causal" and schema["lookahead_frames"] == 0
    assert schema["window_seconds"] == pytest.approx(2 * HOP[sr] / sr, rel=1e-3)
    # 44.1 kHz is analysed at half its rate, behind the half-band filter's 23 samples
    assert schema["analysis_rate"] == sr / 2
    assert schema["filter_delay_seconds"] == pytest.approx(23 / sr, rel=1e-4)
    # ... with its hop and the filter of its halving written out for checks to use
    assert schema["halvings"] == 1 and schema["hop_samples"] == HOP[sr // 2]
    taps = np.asarray(schema["halfband_taps"])
    assert len(taps) == HALFBAND_TAPS and taps[HALFBAND_TAPS // 2] == 0.5 and np.array_equal(taps, taps[::-1])
    distance = np.abs(np.arange(HALFBAND_TAPS) - HALFBAND_TAPS // 2)
    assert not taps[(distance % 2 == 0) & (distance > 0)].any()  # half-band: zero at even distances
    assert taps.sum() == pytest.approx(1.0, abs=1e-12)  # a gain of 1 at 0 Hz
    channels = schema["channels"]
    assert [c["index"] for c in channels] == list(range(CHANNELS))
    names = [c["name"] for c in channels]
    assert len(set(names)) == len(names), "channel names must be unique"
    for c in channels:
        assert c["name"] and isinstance(c["unit"], str) and c["unit"], c
        assert c["typical_min"] < c["typical_max"], c
        assert c["provided"] is True, c
    required = {f"mfcc_{i}" for i in range(16)} | {f"mfcc_delta_{i}" for i in range(16)} | {
        "pitch", "pitch_confidence", "pitch_change", "voiced", "beat", "beat_phase", "tempo", "tempo_confidence",
        "beat_accent", "rms", "loudness", "envelope", "onset_strength", "onset"}
    assert required <= set(names), required - set(names)
    assert names[:16] == [f"mfcc_{i}" for i in range(16)]
    assert names[16:32] == [f"mfcc_delta_{i}" for i in range(16)]

    # frame 0 stands for time 0 and has heard nothing
    assert values[0, col["rms"]] == 0.0 and values[0, col["voiced"]] == 0.0
    steady = values[5:]  # past the first analysis windows
    voiced = steady[:, col["voiced"]] > 0.5
    assert voiced.mean() > 0.95
    pitch = steady[voiced, col["pitch"]]
    assert np.median(pitch) == pytest.approx(69.0, abs=0.1)
    assert np.max(np.abs(pitch - 69.0)) < 0.3
    rms = steady[:, col["rms"]]
    assert np.median(rms) == pytest.approx(0.5 / math.sqrt(2), rel=0.02)
    assert np.abs(steady[:, col["loudness"]] - 20 * np.log10(rms)).max() < 0.01


def test_quiet_prints_nothing_and_the_default_run_reports_on_stderr(cli, tmp_path):
    wav = wav_file(tmp_path / "tone.wav", tone(44100, 0.5), 44100)
    quiet = run(cli, "features", wav, "--out", tmp_path / "q.npy", "--quiet")
    assert quiet.returncode == 0 and quiet.stdout == "" and quiet.stderr == ""
    loud = run(cli, "features", wav, "--out", tmp_path / "l.npy")
    assert loud.returncode == 0 and loud.stdout == ""
    assert "51 frames" in loud.stderr, loud.stderr


# ---------------------------------------------------------------------------------------------
# frame rates: counts, and the same instant gives the same frame whatever the rate


@pytest.mark.parametrize("sr,fps,n", [
    (44100, 30, 75093), (44100, 60, 75093), (44100, 100, 75093), (22050, 60, 37608), (48000, 30, 81723),
    (22050, 100, 37608),
    # 1.249977 s: frame 125 would stand for 1.25 s, half a sample past the end, so there are 125 frames
    (22050, 100, 27562),
])
def test_frame_count_follows_the_frame_rate(cli, tmp_path, sr, fps, n):
    wav = wav_file(tmp_path / "tone.wav", tone(sr, n=n), sr)
    values, schema, col = features(cli, wav, tmp_path / "f.npy", "--fps", fps)
    assert values.shape == (expected_frames(n, sr, fps), CHANNELS)
    assert schema["frame_rate"] == fps and schema["frames"] == len(values)
    voiced = values[:, col["voiced"]] > 0.5
    assert voiced[3:].mean() > 0.9
    assert np.median(values[voiced, col["pitch"]]) == pytest.approx(69.0, abs=0.1)


def test_frames_at_the_same_instant_agree_across_frame_rates(cli, tmp_path):
    sr = 44100
    rng = np.random.default_rng(3)
    y = tone(sr, 2.0) * (0.5 + 0.5 * np.sin(2 * np.pi * 1.3 * np.arange(2 * sr) / sr)) + 0.05 * rng.standard_normal(2 * sr)
    wav = wav_file(tmp_path / "mix.wav", y, sr)
    f30, _, col = features(cli, wav, tmp_path / "a.npy", "--fps", 30)
    f60, _, _ = features(cli, wav, tmp_path / "b.npy", "--fps", 60)
    # frame k at 30 frames/s and frame 2k at 60 frames/s stand for the same instant, k * 1470 samples
    mfcc_and_level = [col[f"mfcc_{i}"] for i in range(16)] + [col["rms"], col["spectral_centroid"]]
    np.testing.assert_allclose(f30[:, mfcc_and_level], f60[::2][: len(f30), mfcc_and_level], rtol=1e-5, atol=1e-5)


def test_centred_deltas_are_the_causal_ones_two_frames_earlier(cli, tmp_path):
    sr = 44100
    rng = np.random.default_rng(4)
    y = 0.3 * rng.standard_normal(sr) * np.repeat(rng.uniform(0.1, 1, 20), sr // 20 + 1)[:sr]
    wav = wav_file(tmp_path / "noise.wav", y, sr)
    causal, _, col = features(cli, wav, tmp_path / "c.npy")
    centred, schema, _ = features(cli, wav, tmp_path / "d.npy", "--delta", "centred")
    assert schema["delta"] == "centred" and schema["lookahead_frames"] == 2
    assert centred.shape == causal.shape
    deltas = [col[f"mfcc_delta_{i}"] for i in range(16)]
    # causal deltas at k describe frame k-2; centred ones at k describe frame k
    np.testing.assert_allclose(centred[2:-2, deltas], causal[4:, deltas], rtol=1e-5, atol=1e-5)
    others = [i for i in range(CHANNELS) if i not in deltas]
    np.testing.assert_array_equal(centred[:, others], causal[:, others])


# ---------------------------------------------------------------------------------------------
# CSV


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=np.float64)


def test_csv_holds_the_same_numbers_as_npy(cli, tmp_path):
    sr = 48000
    rng = np.random.default_rng(5)
    y = tone(sr, 1.5, freq=330) + 0.1 * rng.standard_normal(int(1.5 * sr))
    wav = wav_file(tmp_path / "in.wav", y, sr)
    values, schema, _ = features(cli, wav, tmp_path / "f.npy", "--fps", 60)
    proc = run(cli, "features", wav, "--out", tmp_path / "f.csv", "--fps", 60, "--quiet")
    assert proc.returncode == 0, proc.stderr
    header, table = read_csv(tmp_path / "f.csv")
    assert header == ["time"] + [c["name"] for c in schema["channels"]]
    assert table.shape == (len(values), CHANNELS + 1)
    np.testing.assert_allclose(table[:, 0], np.arange(len(values)) / 60, atol=1e-6)
    np.testing.assert_array_equal(table[:, 1:].astype(np.float32), values)  # %.9g round-trips a float32
    assert not list(tmp_path.glob("*.partial"))


def test_format_option_overrides_the_extension(cli, tmp_path):
    wav = wav_file(tmp_path / "in.wav", tone(44100, 0.3), 44100)
    assert run(cli, "features", wav, "--out", tmp_path / "f.txt", "--format", "csv", "--quiet").returncode == 0
    assert (tmp_path / "f.txt").read_text().startswith("time,mfcc_0,")
    assert run(cli, "features", wav, "--out", tmp_path / "g.dat", "--quiet").returncode == 0
    assert np.load(tmp_path / "g.dat").shape == (expected_frames(int(0.3 * 44100), 44100, 100), CHANNELS)
    assert (tmp_path / "g.schema.json").exists()


# ---------------------------------------------------------------------------------------------
# beats on a click track


def click_track(sr, bpm, seconds, noise_db=-60.0, first=0.5, seed=6):
    rng = np.random.default_rng(seed)
    n = int(seconds * sr)
    y = rng.standard_normal(n) * 10 ** (noise_db / 20)
    clicks = np.arange(first, seconds - 0.1, 60.0 / bpm)
    length = int(0.05 * sr)
    blip = (0.3 * rng.standard_normal(length) + 0.5 * np.sin(2 * np.pi * 1500 * np.arange(length) / sr)) * np.exp(
        -np.arange(length) / (0.008 * sr))
    for c in clicks:
        i = int(round(c * sr))
        y[i:i + length] += blip[: n - i]
    return y, clicks


def test_a_click_track_at_120_bpm_gives_its_tempo_and_beats(cli, tmp_path):
    sr = 44100
    y, clicks = click_track(sr, 120.0, 20.0)
    values, _, col = features(cli, wav_file(tmp_path / "clicks.wav", y, sr), tmp_path / "c.npy")
    t = np.arange(len(values)) / 100
    later = t >= 6.0
    tempo = values[later, col["tempo"]]
    # aubio's tempo reads about 1.5% fast here (121.8 BPM); 3% still tells 120 from its neighbours
    assert np.median(tempo) == pytest.approx(120.0, rel=0.03)
    assert np.mean(np.abs(tempo / 120.0 - 1) < 0.03) > 0.9
    assert np.median(values[later, col["tempo_confidence"]]) > 0.5

    beats = t[(values[:, col["beat"]] > 0.5) & (t >= 5.0)]
    expected = clicks[(clicks >= 5.0) & (clicks <= t[-1] - 0.1)]
    recall = np.mean([np.min(np.abs(beats - c)) <= 0.07 for c in expected]) if len(beats) else 0.0
    precision = np.mean([np.min(np.abs(expected - b)) <= 0.07 for b in beats]) if len(beats) else 0.0
    assert recall >= 0.9 and precision >= 0.9, (recall, precision, beats)

    phase = values[np.round(expected * 100).astype(int), col["beat_phase"]]
    assert np.mean(np.minimum(phase, 1 - phase) < 0.15) >= 0.8, phase

    # aubio reports an onset once its peak picker has seen the peak: the flag comes 40-50 ms after the click
    onsets = t[values[:, col["onset"]] > 0.5]
    lags = np.array([np.min(onsets[onsets >= c - 0.01] - c, initial=1.0) for c in clicks[clicks < t[-1] - 0.1]])
    assert np.mean(lags <= 0.08) >= 0.9 and np.median(lags) < 0.06, lags


# ---------------------------------------------------------------------------------------------
# channels and sample rates


def test_stereo_is_downmixed_to_the_mean_of_its_channels(cli, tmp_path):
    sr = 44100
    y = tone(sr, 1.0, freq=523.25, amplitude=0.4)
    mono, _, col = features(cli, wav_file(tmp_path / "mono.wav", y, sr), tmp_path / "m.npy")
    same, _, _ = features(cli, wav_file(tmp_path / "same.wav", np.stack([y, y], 1), sr), tmp_path / "s.npy")
    np.testing.assert_allclose(same, mono, rtol=1e-5, atol=1e-5)
    left, _, _ = features(cli, wav_file(tmp_path / "left.wav", np.stack([y, 0 * y], 1), sr), tmp_path / "l.npy")
    assert np.median(left[5:, col["rms"]]) == pytest.approx(0.5 * np.median(mono[5:, col["rms"]]), rel=0.01)
    assert np.median(left[5:, col["pitch"]]) == pytest.approx(72.0, abs=0.1)
    opposed, _, _ = features(cli, wav_file(tmp_path / "opp.wav", np.stack([y, -y], 1), sr), tmp_path / "o.npy")
    assert opposed[:, col["rms"]].max() < 1e-4 and opposed[:, col["voiced"]].max() == 0.0


@pytest.mark.parametrize("sr", [22050, 44100, 48000])
def test_every_common_sample_rate_gives_the_same_pitch_and_level(cli, tmp_path, sr):
    n = sr + sr // 4 + 7
    values, schema, col = features(cli, wav_file(tmp_path / "t.wav", tone(sr, n=n), sr), tmp_path / "t.npy")
    assert schema["sample_rate"] == sr
    assert schema["window_seconds"] == pytest.approx(2 * HOP[sr] / sr, rel=1e-3)
    assert schema["hop_samples"] << schema["halvings"] == HOP[sr] and sr >> schema["halvings"] < 40000
    assert values.shape == (expected_frames(n, sr, 100), CHANNELS)
    voiced = values[5:, col["voiced"]] > 0.5
    assert voiced.mean() > 0.95
    assert np.median(values[5:][voiced, col["pitch"]]) == pytest.approx(69.0, abs=0.1)
    assert np.median(values[5:, col["rms"]]) == pytest.approx(0.5 / math.sqrt(2), rel=0.02)


def test_nan_and_infinite_samples_are_read_as_silence_with_a_warning(cli, tmp_path):
    sr = 44100
    y = tone(sr, 1.0).astype(np.float32)
    y[1000:1100] = np.nan
    y[5000] = np.inf
    wav = write_float_wav(tmp_path / "nan.wav", y, sr)
    proc = run(cli, "features", wav, "--out", tmp_path / "n.npy", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "101 NaN or infinite samples" in proc.stderr, proc.stderr
    values = np.load(tmp_path / "n.npy")
    assert values.shape == (101, CHANNELS) and np.isfinite(values).all()


# ---------------------------------------------------------------------------------------------
# bad input: exit code 1, one line saying what is wrong, nothing left behind


def bad_input(kind, folder):
    sr = 44100
    path = folder / f"{kind}.wav"
    if kind == "garbage":
        path.write_bytes(np.random.default_rng(7).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    elif kind == "text":
        path.write_text("this is not audio\n" * 50)
    elif kind == "empty-file":
        path.write_bytes(b"")
    elif kind == "zero-length-wav":
        write_wav(path, np.zeros(0), sr)
    elif kind in ("truncated-header", "truncated-data"):
        whole = wav_file(folder / "whole.tmp", tone(sr, 1.0), sr).read_bytes()
        (folder / "whole.tmp").unlink()
        path.write_bytes(whole[:30] if kind == "truncated-header" else whole[: 44 + (len(whole) - 44) // 2])
    elif kind == "missing":
        pass
    return path


def assert_failed_cleanly(proc, folder, before, mention=None):
    assert proc.returncode == 1, (proc.returncode, proc.stderr)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one line on stderr, got:\n{proc.stderr}"
    assert lines[0].startswith("cadenza-cli: ") and "usage" not in lines[0], lines[0]
    if mention:
        assert mention in lines[0], lines[0]
    after = {p.relative_to(folder) for p in folder.rglob("*")}
    assert after == before, f"left behind: {sorted(map(str, after - before))}"
    assert not list(folder.rglob("*.partial"))


@pytest.mark.parametrize("kind", ["garbage", "text", "empty-file", "zero-length-wav", "truncated-header",
                                  "truncated-data", "missing"])
def test_unreadable_input_fails_with_one_line_and_writes_nothing(cli, tmp_path, kind):
    path = bad_input(kind, tmp_path)
    (tmp_path / "out").mkdir()
    before = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    proc = run(cli, "features", path, "--out", tmp_path / "out" / "f.npy")
    assert_failed_cleanly(proc, tmp_path, before, mention=path.name)


def unwritable(kind, folder):
    if kind == "missing-folder":
        return folder / "no" / "such" / "f.npy"
    if kind == "missing-folder-csv":
        return folder / "nowhere" / "f.csv"
    if kind == "parent-is-a-file":
        (folder / "file").write_text("x")
        return folder / "file" / "f.npy"
    if kind == "out-is-a-folder":
        (folder / "taken").mkdir()
        (folder / "taken" / "inside").write_text("keep")
        return folder / "taken"
    if kind == "schema-blocked":
        # OUT.npy could be written but OUT.schema.json cannot: features without their schema must not stay
        (folder / "f.schema.json").mkdir()
        return folder / "f.npy"
    if kind == "read-only-folder":
        (folder / "ro").mkdir()
        os.chmod(folder / "ro", 0o555)
        return folder / "ro" / "f.npy"
    raise AssertionError(kind)


def test_other_formats_are_decoded_by_ffmpeg_into_the_same_features(cli, tmp_path):
    """FLAC is lossless: through ffmpeg it must give the WAV's features exactly."""
    sr = 44100
    y = np.concatenate([tone(sr, 1.0, freq=220.0), tone(sr, 1.0, freq=330.0) * 0.5])
    wav = wav_file(tmp_path / "in.wav", y, sr)
    flac = tmp_path / "-in.flac"  # a name like an option stays a file name
    subprocess.run(["ffmpeg", "-nostdin", "-loglevel", "error", "-i", str(wav), str(flac)], check=True)
    direct, _, _ = features(cli, wav, tmp_path / "w.npy")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    proc = subprocess.run([str(cli), "features", str(flac), "--out", str(tmp_path / "f.npy"), "--quiet"],
                          capture_output=True, text=True, timeout=60, env={**os.environ, "TMPDIR": str(scratch)})
    assert proc.returncode == 0, proc.stderr
    decoded = np.load(tmp_path / "f.npy")
    np.testing.assert_array_equal(decoded, direct)
    assert not list(scratch.iterdir()), "the decoded WAV and ffmpeg's messages are removed"


def test_without_ffmpeg_other_formats_fail_naming_it(cli, tmp_path):
    wav = wav_file(tmp_path / "in.wav", tone(44100, 0.3), 44100)
    flac = tmp_path / "in.flac"
    subprocess.run(["ffmpeg", "-nostdin", "-loglevel", "error", "-i", str(wav), str(flac)], check=True)
    before = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    proc = subprocess.run([str(cli), "features", str(flac), "--out", str(tmp_path / "f.npy")], capture_output=True,
                          text=True, timeout=60, env={**os.environ, "PATH": str(tmp_path / "nowhere")})
    assert_failed_cleanly(proc, tmp_path, before, mention="ffmpeg, which is not on the PATH")
    assert features(cli, wav, tmp_path / "w.npy")[0].shape[0] > 0, "WAV needs no ffmpeg"


@pytest.mark.parametrize("kind", ["missing-folder", "missing-folder-csv", "parent-is-a-file", "out-is-a-folder",
                                  "schema-blocked", "read-only-folder"])
def test_unwritable_output_fails_with_one_line_and_leaves_nothing(cli, tmp_path, kind):
    if kind == "read-only-folder" and os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    wav = wav_file(tmp_path / "in.wav", tone(44100, 0.5), 44100)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = unwritable(kind, out_dir)
    before = {p.relative_to(out_dir) for p in out_dir.rglob("*")}
    try:
        proc = run(cli, "features", wav, "--out", out, "--quiet")
        assert_failed_cleanly(proc, out_dir, before)
    finally:
        if kind == "read-only-folder":
            os.chmod(out_dir / "ro", 0o755)


# ---------------------------------------------------------------------------------------------
# bad options: exit code 2 with the usage


@pytest.mark.parametrize("args", [
    [],
    ["features"],
    ["features", "IN.wav"],
    ["features", "IN.wav", "--out"],
    ["features", "--out", "x.npy"],
    ["features", "IN.wav", "--out", "x.npy", "--fps", "0"],
    ["features", "IN.wav", "--out", "x.npy", "--fps", "1001"],
    ["features", "IN.wav", "--out", "x.npy", "--fps", "abc"],
    ["features", "IN.wav", "--out", "x.npy", "--fps", "12.5"],
    ["features", "IN.wav", "--out", "x.npy", "--fps"],
    ["features", "IN.wav", "--out", "x.npy", "--delta", "ahead"],
    ["features", "IN.wav", "--out", "x.npy", "--format", "wav"],
    ["features", "IN.wav", "--out", "x.npy", "--bogus"],
    ["features", "IN.wav", "IN.wav", "--out", "x.npy"],
    ["frobnicate", "IN.wav"],
], ids=lambda a: " ".join(a) or "nothing")
def test_bad_options_exit_2_with_the_usage_and_write_nothing(cli, tmp_path, args):
    write_wav(tmp_path / "IN.wav", tone(44100, 0.2), 44100)
    proc = run(cli, *args, cwd=tmp_path)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert proc.stderr.startswith("cadenza-cli: "), proc.stderr
    assert "usage: cadenza-cli features IN --out OUT" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["IN.wav"]


def test_help_prints_the_usage_and_succeeds(cli):
    proc = run(cli, "--help")
    assert proc.returncode == 0 and proc.stdout.startswith("usage: cadenza-cli features")


def midi_file(path, notes, bpm=120.0, ticks=480):
    """A type-0 SMF: `notes` are (beat, length in beats, key, velocity) at a constant tempo."""
    def varlen(n):
        out = [n & 0x7F]
        n >>= 7
        while n:
            out.insert(0, (n & 0x7F) | 0x80)
            n >>= 7
        return bytes(out)

    events = []
    for beat, length, key, velocity in notes:
        events.append((round(beat * ticks), bytes([0x90, key, velocity])))
        events.append((round((beat + length) * ticks), bytes([0x80, key, 0])))
    events.sort(key=lambda e: e[0])
    tempo = round(60_000_000 / bpm)
    track = b"\x00\xff\x51\x03" + tempo.to_bytes(3, "big")
    now = 0
    for tick, message in events:
        track += varlen(tick - now) + message
        now = tick
    track += b"\x00\xff\x2f\x00"
    path.write_bytes(b"MThd" + (6).to_bytes(4, "big") + (0).to_bytes(2, "big") + (1).to_bytes(2, "big")
                     + ticks.to_bytes(2, "big") + b"MTrk" + len(track).to_bytes(4, "big") + track)
    return path


def test_midi_file_gives_symbolic_features_on_the_same_clock(cli, tmp_path):
    melody = [(beat, 0.5, 60 + (beat % 4) * 2, 100) for beat in range(16)]  # C D E F#, 120 BPM
    path = midi_file(tmp_path / "melody.mid", melody)
    proc = run(cli, "features", path, "--out", tmp_path / "m.npy", "--fps", "100")
    assert proc.returncode == 0, proc.stderr
    frames = np.load(tmp_path / "m.npy")
    schema = json.loads((tmp_path / "m.schema.json").read_text())
    assert schema["source_kind"] == "midi" and schema["hop_samples"] == 0 and schema["halvings"] == 0
    provided = {c["name"] for c in schema["channels"] if c["provided"]}
    assert "pitch" in provided and "beat" in provided and "mfcc_0" not in provided
    names = [c["name"] for c in schema["channels"]]
    pitch, beat, tempo = (frames[:, names.index(n)] for n in ("pitch", "beat", "tempo"))
    # Beat b at b * 0.5 s: pitch is the note held then, beats fall on the frames of the notes.
    for b in range(1, 15):
        assert pitch[round(b * 50) + 10] == 60 + (b % 4) * 2
    beat_frames = np.flatnonzero(beat > 0)
    assert len(beat_frames) >= 14
    assert np.all(np.abs((beat_frames / 100.0) / 0.5 - np.round((beat_frames / 100.0) / 0.5)) * 0.5 <= 0.011)
    assert np.allclose(tempo[60:], 120.0)


def test_rendered_midi_gives_audio_features_that_follow_the_notes(cli, tmp_path):
    """MIDI as it sounds: rendered by the build machine's FluidSynth tool, then analysed as audio."""
    melody = [(beat, 0.9, 69 if beat % 2 == 0 else 72, 110) for beat in range(20)]
    path = midi_file(tmp_path / "m.mid", melody)
    rendered = subprocess.run([str(REPO / "build/tools/cadenza-render"), str(path), "--out", str(tmp_path / "m.wav"),
                               "--quiet"], capture_output=True, text=True, timeout=120)
    assert rendered.returncode == 0, rendered.stderr
    frames, schema, col = features(cli, tmp_path / "m.wav", tmp_path / "r.npy")
    assert schema["source_kind"] == "audio" and schema["sample_rate"] == 44100
    assert all(c["provided"] for c in schema["channels"])
    pitch, voiced, rms = (frames[:, col[n]] for n in ("pitch", "voiced", "rms"))
    assert rms[100:900].mean() > 0.003, "FluidSynth made sound"
    heard = np.round(pitch[(voiced > 0)][20:])
    assert np.mean(np.isin(heard, [69, 72])) > 0.8


def test_corrupt_midi_fails_with_the_byte_offset_and_writes_nothing(cli, tmp_path):
    good = midi_file(tmp_path / "good.mid", [(0, 1, 60, 100)]).read_bytes()
    bad = tmp_path / "bad.mid"
    bad.write_bytes(good[:20])
    before = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    proc = run(cli, "features", bad, "--out", tmp_path / "bad.npy")
    assert_failed_cleanly(proc, tmp_path, before, mention="byte ")


def test_beats_from_onsets_ignore_a_tempo_map_that_says_nothing(cli, tmp_path):
    # Played at 90 BPM but saved with the default 120 BPM map: the notes, not the map, hold the beat.
    pulse = [(beat * 120 / 90, 0.2, 60, 100) for beat in range(40)]
    path = midi_file(tmp_path / "live.mid", pulse, bpm=120.0)
    for flag, expected in (([], 120.0), (["--beats-from-onsets"], 90.0)):
        proc = run(cli, "features", path, "--out", tmp_path / "b.npy", *flag)
        assert proc.returncode == 0, proc.stderr
        frames = np.load(tmp_path / "b.npy")
        names = [c["name"] for c in json.loads((tmp_path / "b.schema.json").read_text())["channels"]]
        tempo = frames[:, names.index("tempo")]
        assert abs(np.median(tempo[-300:]) - expected) <= 2.0, (flag, np.median(tempo[-300:]))
