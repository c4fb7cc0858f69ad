"""The learned gesture models: the thesis network's feedback wiring, a tiny training run, the ONNX
export against PyTorch frame by frame and against models/FORMAT.md, the shipped model files, and
the evaluation metrics on signals whose answers are known."""

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from training.evaluate import (FREEZE_SPEED, Unscale, ape, beat_alignment, constant_poses, forward_kinematics,
                               freeze_fraction, kinematic_beats, mean_derivative)
from training.models import COORDS, ThesisLSTM
from training.onnx_export import export, state_size
from training.skeleton import COORDINATE_NAMES, JOINT_INDEX, JOINTS, rest_positions
from training.train import (IMPROVED_CHANNELS, geometric_median, joint_distance, load_model, model_channels, train,
                            training_frames, validation_split)
from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]


def engine_schema_version():
    """The feature schema the C++ engine computes now: models must declare it."""
    header = (REPO / "gdextension" / "core" / "features" / "feature_schema.h").read_text()
    return int(re.search(r"schema_version = (\d+);", header).group(1))


FPS = 100
CHANNELS = ["pitch", "beat", "rms", "onset_strength", "constant"]


def synthetic_set(seed=0):
    """A training set in memory (training.train.load_set's shape): joints that follow the features
    through a smoothed linear map, four 6 s training segments and a held-out one."""
    rng = np.random.default_rng(seed)
    mixing = rng.normal(size=(len(CHANNELS) - 1, COORDS)) * 0.3
    mixing[:, :3] = 0.0  # Hips stay at the origin
    segments = []
    for i, (split, start) in enumerate([("train", 0), ("train", 10), ("train", 20), ("train", 30), ("test", 40)]):
        t = np.arange(6 * FPS) / FPS + start
        x = np.stack([np.sin(2 * np.pi * (0.3 + 0.1 * k) * t + k) for k in range(len(CHANNELS) - 1)], axis=1)
        x = np.concatenate([x, np.zeros((len(t), 1))], axis=1)
        y = np.tanh(np.cumsum(x[:, :-1] @ mixing, axis=0) / 60.0)
        segments.append(({"take": 0, "split": split, "variant": "original", "start": 0, "end": len(t),
                          "source_seconds": [float(start), float(start + 6)]}, x.astype(np.float32), y.astype(np.float32)))
    low, high = np.full(len(CHANNELS), -2.0), np.full(len(CHANNELS), 2.0)
    low[-1] = high[-1] = 5.0  # a channel constant in training scales to 0
    scaler = {"features": {"names": CHANNELS, "min": low.tolist(), "max": high.tolist()},
              "joints": {"names": list(COORDINATE_NAMES), "min": [-0.5] * COORDS, "max": [0.5] * COORDS}}
    manifest = {"fps": FPS, "slice_frames": FPS, "features": CHANNELS, "feature_schema": {"schema_version": engine_schema_version()}, "takes": []}
    return {"dir": REPO / "build" / "synthetic", "manifest": manifest, "scaler": scaler, "segments": segments}


@pytest.fixture(scope="module")
def checkpoints():
    data = synthetic_set()
    # cadenza-gru on every synthetic channel (its default, the MFCCs, are not in this set)
    return data, {name: train(name, data, epochs=3, channels=CHANNELS, log=lambda _: None)
                  for name in ("thesis-lstm64-PBR", "cadenza-gru96")}


def test_thesis_network_feeds_back_its_previous_position_and_velocity():
    torch.manual_seed(0)
    model = ThesisLSTM(3)
    seen = []
    model.input.register_forward_hook(lambda _, inputs, __: seen.append(inputs[0].detach().clone()))
    first = torch.randn(COORDS)
    with torch.no_grad():
        out = model(torch.randn(2, 6, 3), first)
    assert len(seen) == 6 and seen[0].shape == (2, 3 + 2 * COORDS)
    position, velocity = [s[:, 3:3 + COORDS] for s in seen], [s[:, 3 + COORDS:] for s in seen]
    assert torch.equal(position[0], first.expand(2, COORDS)) and torch.equal(velocity[0], torch.zeros(2, COORDS))
    assert torch.allclose(velocity[1], out[:, 0] - first)
    for t in range(1, 6):
        assert torch.equal(position[t], out[:, t - 1])
        if t >= 2:
            assert torch.allclose(velocity[t], out[:, t - 1] - out[:, t - 2])


def test_a_tiny_training_run_reduces_the_loss(checkpoints):
    _, trained = checkpoints
    for name, checkpoint in trained.items():
        history = checkpoint["history"]
        assert len(history) == 3 and history[-1]["train"] < history[0]["train"], (name, history)
        assert checkpoint["best_validation"] == min(h["validation"] for h in history)


def _raw_features(data, x_scaled):
    scaler = data["scaler"]["features"]
    low, high = np.asarray(scaler["min"]), np.asarray(scaler["max"])
    return ((x_scaled + 1.0) / 2.0 * (high - low) + low).astype(np.float32)


def test_onnx_matches_pytorch_frame_by_frame_with_the_state_carried(checkpoints, tmp_path):
    """At batch 1, and with three different sequences in one batch, each row as PyTorch computes it."""
    import onnxruntime

    data, trained = checkpoints
    joints = data["scaler"]["joints"]
    low, high = np.asarray(joints["min"]), np.asarray(joints["max"])
    _, x, _ = data["segments"][-1]
    batch = np.stack([x, x[::-1], 0.5 * x])  # the held-out segment, reversed, quieter
    for name, checkpoint in trained.items():
        model, _ = load_model(checkpoint)
        index = [CHANNELS.index(c) for c in checkpoint["channels"]]
        with torch.no_grad():
            expected = model(torch.tensor(batch[:, :, index]), checkpoint["rest"]).numpy()
        expected = (expected + 1.0) / 2.0 * (high - low) + low
        path = tmp_path / f"{name}.onnx"
        export(checkpoint, path)
        session = onnxruntime.InferenceSession(str(path), providers=["CPUExecutionProvider"])
        raw = _raw_features(data, batch)
        raw[:, :, -1] = 123.0  # the channel constant in training is ignored, whatever it reads live
        raw = raw[:, :, index]
        for rows in ([0], [0, 1, 2]):
            state = np.zeros((len(rows), state_size(checkpoint)), dtype=np.float32)
            got = []
            for t in range(raw.shape[1]):
                out, state = session.run(["joints", "state_out"], {"features": raw[rows, t], "state": state})
                got.append(out)
            got = np.stack(got, axis=1)
            assert np.abs(got - expected[rows]).max() < 1e-5, (name, rows)  # the issue asks 1e-5
            assert np.ptp(got[:, :, 3:], axis=1).max() > 1e-3, f"{name}: the output never moves"
        assert np.abs(expected[0] - expected[1]).max() > 1e-3  # different rows, so mixing them up would show


def format_keys():
    text = (REPO / "models" / "FORMAT.md").read_text()
    return re.findall(r"^\| `(cadenza\.[a-z_]+)` \|", text, flags=re.M)


def check_format(proto):
    """Everything models/FORMAT.md asks of a file; returns its metadata."""
    assert max(o.version for o in proto.opset_import if o.domain in ("", "ai.onnx")) >= 17
    shapes = {v.name: ([d.dim_param or d.dim_value for d in v.type.tensor_type.shape.dim], v.type.tensor_type.elem_type)
              for v in (*proto.graph.input, *proto.graph.output)}
    meta = {p.key: p.value for p in proto.metadata_props}
    assert set(meta) == set(format_keys()) and len(format_keys()) == 9
    f = len(meta["cadenza.channels"].split(","))
    s = shapes["state"][0][1]
    assert [v.name for v in proto.graph.input] == ["features", "state"]
    assert [v.name for v in proto.graph.output] == ["joints", "state_out"]
    n = shapes["features"][0][0]
    assert isinstance(n, str) and n  # the symbolic batch dimension, the same name everywhere
    assert shapes["features"] == ([n, f], onnx.TensorProto.FLOAT) and shapes["state"] == ([n, s], onnx.TensorProto.FLOAT)
    assert shapes["joints"] == ([n, 42], onnx.TensorProto.FLOAT) and shapes["state_out"] == ([n, s], onnx.TensorProto.FLOAT)
    assert 0 < s <= 65536 and meta["cadenza.format"] == "2" and meta["cadenza.schema_version"] == str(engine_schema_version())
    assert meta["cadenza.frame_rate"] == "100" and meta["cadenza.joints"] == ",".join(JOINTS)
    rest = np.array([float(v) for v in meta["cadenza.rest_pose"].split(",")])
    assert rest.shape == (42,) and np.isfinite(rest).all() and np.abs(rest[:3]).max() < 1e-6
    assert meta["cadenza.name"] and meta["cadenza.description"] and "\n" not in meta["cadenza.description"]
    assert meta["cadenza.licence"]
    return meta


def test_the_cpp_runtime_runs_an_exported_model_as_pytorch_does(checkpoints, cli, tmp_path):
    """The whole chain: trained here, exported, run by the C++ runtime (cadenza-cli model) over a
    features file, against PyTorch on the same frames."""
    # The engine's own schema file (from half a second of silence) names the columns.
    write_wav(tmp_path / "quiet.wav", np.zeros(22050), 44100)
    made = subprocess.run([str(cli), "features", str(tmp_path / "quiet.wav"), "--out", str(tmp_path / "f.npy"),
                           "--quiet"], capture_output=True, text=True, timeout=120)
    assert made.returncode == 0, made.stderr
    schema = json.loads((tmp_path / "f.schema.json").read_text())
    names = [c["name"] for c in schema["channels"]]
    data, trained = checkpoints
    _, x, _ = data["segments"][-1]
    checkpoint = trained["thesis-lstm64-PBR"]  # pitch, beat, rms: engine channels
    index = [CHANNELS.index(c) for c in checkpoint["channels"]]
    model, _ = load_model(checkpoint)
    with torch.no_grad():
        expected = model(torch.tensor(x[None, :, index]), checkpoint["rest"])[0].numpy()
    joints = data["scaler"]["joints"]
    low, high = np.asarray(joints["min"]), np.asarray(joints["max"])
    expected = (expected + 1.0) / 2.0 * (high - low) + low
    # The raw features in a full-width engine file, each in its schema column.
    raw = _raw_features(data, x)
    features = np.zeros((len(raw), len(names)), np.float32)
    for c in checkpoint["channels"]:
        features[:, names.index(c)] = raw[:, CHANNELS.index(c)]
    np.save(tmp_path / "f.npy", features)  # the frames replaced, the engine's schema file kept
    export(checkpoint, tmp_path / "m.onnx")
    run = subprocess.run([str(cli), "model", str(tmp_path / "m.onnx"), str(tmp_path / "f.npy"), "--out",
                          str(tmp_path / "j.npy")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    got = np.load(tmp_path / "j.npy")
    assert got.shape == expected.shape
    assert np.abs(got - expected).max() < 1e-4
    # A features file from another schema is refused, naming both.
    (tmp_path / "f.schema.json").write_text(json.dumps(dict(schema, schema_version=1)))
    run = subprocess.run([str(cli), "model", str(tmp_path / "m.onnx"), str(tmp_path / "f.npy"), "--out",
                          str(tmp_path / "k.npy")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 1 and "schema 1" in run.stderr and not (tmp_path / "k.npy").exists()


def test_the_export_follows_the_format(checkpoints, tmp_path):
    data, trained = checkpoints
    for name, checkpoint in trained.items():
        meta = check_format(export(checkpoint, tmp_path / "m.onnx"))
        assert meta["cadenza.channels"] == ",".join(checkpoint["channels"]) and meta["cadenza.name"] == name
        pieces, _, _ = validation_split(data)
        # the thesis network's rest pose: the frames it steps on; cadenza-gru's: every training frame
        frames = np.concatenate([y for _, y in pieces]) if name.startswith("thesis") else training_frames(data)
        assert checkpoint["rest"].numpy() == pytest.approx(frames.mean(axis=0), abs=1e-6)
        rest = np.array([float(v) for v in meta["cadenza.rest_pose"].split(",")])
        assert rest == pytest.approx(0.5 * checkpoint["rest"].numpy(), abs=1e-5)  # metres, joint range -0.5..0.5


@pytest.mark.parametrize("file, name, channels", [("default.onnx", "cadenza-gru96-notes", 9),
                                                  ("thesis-lstm64-pbr.onnx", "thesis-lstm64-PBR", 3)])
def test_the_shipped_models_follow_the_format_and_run(file, name, channels):
    import onnxruntime

    path = REPO / "models" / file
    meta = check_format(onnx.load(path))
    assert meta["cadenza.name"] == name and len(meta["cadenza.channels"].split(",")) == channels
    assert meta["cadenza.licence"] == "GPL-3.0-or-later" and path.stat().st_size < 256_000  # small
    session = onnxruntime.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    state = np.zeros((2, session.get_inputs()[1].shape[1]), dtype=np.float32)
    joints, state = session.run(None, {"features": np.zeros((2, channels), np.float32), "state": state})
    rest = np.array([float(v) for v in meta["cadenza.rest_pose"].split(",")])
    assert joints.shape == (2, 42) and np.isfinite(joints).all()
    assert np.abs(joints - rest).max() < 0.3  # near the rest pose, in metres


def test_the_shipped_model_hears_what_midi_and_audio_both_give_and_no_absolute_level(tmp_path):
    # The learned half moves on every input only if the symbolic analysis of MIDI fills every
    # channel the model reads, and moves alike at any level only if none of them is a level in
    # dBFS (rms, loudness, envelope; the spectra's MFCCs carry it too).
    from training.engine_features import engine_features
    from training.performances import PIECES, write_midi

    channels = check_format(onnx.load(REPO / "models" / "default.onnx"))["cadenza.channels"].split(",")
    midi = tmp_path / "chorale.mid"
    write_midi(PIECES["chorale"](), midi)
    _, schema = engine_features(midi, tmp_path / "chorale.npy", 100)
    provided = {c["name"] for c in schema["channels"] if c["provided"]}
    assert schema["source_kind"] == "midi" and set(channels) <= provided, set(channels) - provided
    assert not {"rms", "loudness", "envelope"} & set(channels) and not any(c.startswith("mfcc") for c in channels)


def test_the_exporter_refuses_a_model_not_at_100_frames_per_second(checkpoints, tmp_path):
    _, trained = checkpoints
    wrong = dict(trained["cadenza-gru96"], fps=30)
    with pytest.raises(ValueError, match="100"):
        export(wrong, tmp_path / "wrong.onnx")
    assert list(tmp_path.iterdir()) == []


# --- metrics ---------------------------------------------------------------------------------------

def moving(path_x):
    """Positions (frames, 42) where every joint but Hips follows x = path_x."""
    positions = np.zeros((len(path_x), 14, 3))
    positions[:, 1:, 0] = np.asarray(path_x)[:, None]
    return positions.reshape(len(path_x), -1)


def test_jerk_of_a_cubic_and_acceleration_of_a_parabola():
    t = np.arange(300) / FPS
    assert mean_derivative(moving(0.5 * t ** 3), FPS, 3) == pytest.approx(3.0, rel=1e-6)  # d3/dt3 of t^3/2
    assert mean_derivative(moving(2.0 * t ** 2), FPS, 2) == pytest.approx(4.0, rel=1e-6)
    assert mean_derivative(moving(2.0 * t ** 2), FPS, 3) == pytest.approx(0.0, abs=1e-6)


def test_beat_alignment_of_a_motion_with_known_speed_minima():
    t = np.arange(10 * FPS) / FPS
    f = 1.0  # speed 1 + cos(2 pi t): minima at 0.5, 1.5, ... s
    positions = moving(0.1 * (t + np.sin(2 * np.pi * f * t) / (2 * np.pi * f)))
    beats = kinematic_beats(positions, FPS)
    assert beats == pytest.approx(np.arange(10) + 0.5, abs=0.011)
    music = np.arange(1, 9) + 0.5
    assert beat_alignment(beats, music) == pytest.approx(1.0, abs=0.01)
    assert beat_alignment(beats, music + 0.1) == pytest.approx(np.exp(-0.5), abs=0.035)  # d = 0.1 s, +-half a frame
    assert beat_alignment(beats, music + 0.5) < 1e-5
    assert beat_alignment(kinematic_beats(moving(np.zeros(500)), FPS), music) == 0.0  # standing still
    with pytest.raises(ValueError):
        beat_alignment(beats, [])


def test_freeze_detector_tells_a_frozen_sequence_from_a_moving_one():
    t = np.arange(7 * FPS) / FPS  # six whole 1 s windows of speed
    swaying = moving(0.1 * np.sin(2 * np.pi * t))  # about 0.4 m/s
    still = moving(np.zeros(len(t)))
    half = moving(np.where(t < 3, 0.1 * np.sin(2 * np.pi * t), 0.0))
    assert freeze_fraction(swaying, swaying, FPS) == 0.0
    assert freeze_fraction(still, swaying, FPS) == 1.0
    assert freeze_fraction(half, swaying, FPS) == pytest.approx(0.5)
    twitching = still.copy()
    twitching[::FPS // 2, 3:] += 0.05  # a 5 cm jerk twice a second moves the mean speed, not the median
    assert freeze_fraction(twitching, swaying, FPS) == 1.0
    tiny = moving(0.2 * FREEZE_SPEED / (2 * np.pi) * np.sin(2 * np.pi * t))  # moves, but below the threshold
    assert freeze_fraction(tiny, swaying, FPS) == 1.0
    with pytest.raises(ValueError, match="never moves"):
        freeze_fraction(swaying, still, FPS)


def test_forward_kinematics_of_the_procedural_offsets():
    rest = rest_positions() - rest_positions()[JOINT_INDEX["Hips"]]
    assert forward_kinematics(rest, np.zeros((2, 14, 3)))[0] == pytest.approx(rest)
    turn = np.zeros((1, 14, 3))
    turn[0, JOINT_INDEX["Hips"], 1] = 90.0  # the whole body turns left: its left hand goes from +X to -Z
    turned = forward_kinematics(rest, turn)[0]
    hand = rest[JOINT_INDEX["LeftHand"]]
    assert turned[JOINT_INDEX["LeftHand"]] == pytest.approx([0.0, hand[1], -hand[0]], abs=1e-9)
    nod = np.zeros((1, 14, 3))
    nod[0, JOINT_INDEX["Neck"], 0] = 30.0  # the neck pitches forward: the head moves to +Z, the neck stays
    nodded = forward_kinematics(rest, nod)[0]
    assert nodded[JOINT_INDEX["Neck"]] == pytest.approx(rest[JOINT_INDEX["Neck"]])
    assert nodded[JOINT_INDEX["Head"], 2] > 0.04 and nodded[JOINT_INDEX["LeftHand"]] == pytest.approx(hand)


# --- cadenza-gru's recipe: the APE loss, the geometric median, the training frames ----------------

def test_joint_distance_is_the_evaluations_ape_in_metres():
    rng = np.random.default_rng(3)
    scaler = {"min": rng.uniform(-0.6, -0.1, COORDS).tolist(), "max": rng.uniform(0.1, 0.6, COORDS).tolist()}
    a, b = rng.uniform(-1, 1, (50, COORDS)), rng.uniform(-1, 1, (50, COORDS))
    a[:, :3] = b[:, :3] = 0.0  # Hips at the origin: 0 in both, so it only counts in the number of joints
    unscale = Unscale(scaler)
    half_span = torch.tensor((np.array(scaler["max"]) - np.array(scaler["min"])) / 2.0)
    got = joint_distance(torch.tensor(a), torch.tensor(b), half_span, eps=0.0).item()
    assert got * 14 / 13 == pytest.approx(ape(unscale(a), unscale(b)), rel=1e-9)


def test_geometric_median_is_the_constant_pose_with_the_least_ape():
    rng = np.random.default_rng(4)
    scaler = {"min": [-0.5] * COORDS, "max": [0.5] * COORDS}
    y = rng.normal(0.0, 0.2, (400, COORDS))
    y[:100] += 0.6  # a skewed cloud: a quarter of the frames far off, which drags the mean
    y[:, :3] = 0.0
    median = geometric_median(y, scaler)
    unscale = Unscale(scaler)
    best = ape(unscale(np.repeat(median[None], len(y), 0)), unscale(y))
    assert best < ape(unscale(np.repeat(y.mean(axis=0)[None], len(y), 0)), unscale(y)) - 1e-3
    for _ in range(20):  # no nudge of any joint does better
        nudged = median + rng.normal(0.0, 0.02, COORDS) * (np.arange(COORDS) >= 3)
        assert ape(unscale(np.repeat(nudged[None], len(y), 0)), unscale(y)) >= best - 1e-9
    three = np.zeros((3, COORDS))
    three[:, 3] = [-0.5, 0.1, 0.9]  # collinear points on one axis: the middle one
    assert geometric_median(three, scaler)[3] == pytest.approx(0.1, abs=1e-6)


def test_the_still_baselines_and_cadenzas_rest_come_from_training_frames_only():
    data = synthetic_set()
    frames = training_frames(data)
    assert len(frames) == sum(len(y) for r, _, y in data["segments"] if r["split"] == "train")
    before = constant_poses(data)
    data["segments"][-1] = (data["segments"][-1][0], data["segments"][-1][1], data["segments"][-1][2] + 0.5)  # the test frames
    mirrored = dict(data["segments"][0][0], variant="original+mirror")
    data["segments"].append((mirrored, data["segments"][0][1], data["segments"][0][2] - 0.7))
    after = constant_poses(data)
    for name in before:  # neither the held-out frames nor a mirrored copy move them
        assert after[name] == pytest.approx(before[name], abs=1e-12)
    assert before["mean pose"] == pytest.approx(Unscale(data["scaler"]["joints"])(frames.mean(axis=0)))


def test_cadenza_gru_defaults_to_the_mfccs_and_records_its_recipe(checkpoints):
    assert model_channels("cadenza-gru96", ["pitch"] + IMPROVED_CHANNELS) == IMPROVED_CHANNELS
    assert IMPROVED_CHANNELS == [f"mfcc_{i}" for i in range(16)] + [f"mfcc_delta_{i}" for i in range(16)]
    assert model_channels("cadenza-gru96", CHANNELS, "all") == CHANNELS
    assert model_channels("cadenza-gru96", CHANNELS, "rms, pitch") == ["rms", "pitch"]
    assert model_channels("thesis-lstm64-PR", CHANNELS, "all") == ["pitch", "rms"]
    _, trained = checkpoints
    assert trained["cadenza-gru96"]["recipe"] == {"position_loss": "distance", "center": "median", "rest_from": "training"}
    with pytest.raises(ValueError):
        train("cadenza-gru96", synthetic_set(), epochs=1, channels=CHANNELS, position_loss="huber", log=lambda _: None)
