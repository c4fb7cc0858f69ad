"""Evaluates the gesture models on the training set's held-out (test) segments.

    python3 -m training.evaluate [--dataset build/dataset/pianist] [--models build/models] [--out build/evaluation]
                                 [--plots models]

Every model runs free, as the runtime runs it: from the zero state (the rest pose, no velocity)
at the first frame of each held-out segment to its last, fed only the music. Compared with:
`mean pose` (the mean of every training frame, training.train.training_frames: the training split's
original and time-stretched frames, validation block included, no mirrored copy, no test frame,
standing still), `median pose` (the same frames' per-joint geometric median: the constant pose
with the least APE on the training frames) and `procedural` (cadenza-cli gestures on the take's
audio: per-frame rotation offsets of the 14 joints, applied to the mean pose's bones by forward
kinematics, each joint's local axes taken as the character's).

Metrics (positions in metres, hip-centred; Hips, always 0, left out of the joint averages):
- MSE: mean squared error in the training set's scaled units ([-1, 1]), as the thesis's loss.
- APE: mean Euclidean distance per joint and frame (thesis 4.1.1), metres.
- acceleration, jerk: mean norm of the 2nd and 3rd finite differences times fps^2 and fps^3
  (m/s^2, m/s^3), and their ratio to the ground truth's (1 is best).
- beat alignment: kinematic beats are the local minima of the mean joint speed, smoothed by a
  Gaussian of sigma 0.08 s (the 5 frames at 60 fps of AIST++'s code); for each music beat (the
  engine's `beat` flag) the distance d to the nearest kinematic beat scores exp(-d^2 / (2 sigma^2))
  with sigma = 0.1 s; the mean over music beats (as in Bailando). No kinematic beat scores 0.
- freeze: 1 s windows; a window freezes when the median over its frames of the mean joint speed
  is below 0.02 m/s (`FREEZE_SPEED`) while the ground truth's is above it; the fraction of such
  windows among those where the truth moves. The median, so that a still pose with a twitch on
  every beat still counts as frozen.
- quiet energy: the mean joint speed over the quietest third of the windows (engine `rms`),
  divided by the ground truth's there (1 is best; 0 is frozen).

The ground truth is MediaPipe's pose, whose frame-to-frame jitter dominates its acceleration and
jerk; the row `ground truth, smoothed` (a Gaussian of sigma 1/30 s, one source video frame) is
there to show how much: a reference, not a model.

Writes OUT/evaluation.json, OUT/evaluation.md (the table) and PNG plots (to --plots if given).
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation

from .atomic import replacing, write_json
from .engine_features import default_cli
from .models import COORDS
from .motion import joint_speed, mean_derivative, moving_joints, window_speeds
from .skeleton import JOINT_INDEX, JOINT_TABLE, JOINTS
from .take import load_take
from .train import MODELS, REPO, geometric_median, load_model, load_set, training_frames

FREEZE_SPEED = 0.02  # m/s, mean over the 13 moving joints
KINEMATIC_SMOOTHING = 0.08  # s
BEAT_SIGMA = 0.1  # s
REFERENCE_SMOOTHING = 1 / 30  # s, one frame of the source video


def ape(pred, truth):
    return float(np.linalg.norm(moving_joints(pred) - moving_joints(truth), axis=-1).mean())


def kinematic_beats(positions, fps, smoothing=KINEMATIC_SMOOTHING):
    """Times (s) of the local minima of the smoothed mean joint speed (the first frame of a flat
    bottom; none where the speed is constant)."""
    speed = gaussian_filter1d(joint_speed(positions, fps), smoothing * fps)
    minima = np.flatnonzero((speed[1:-1] < speed[:-2]) & (speed[1:-1] <= speed[2:])) + 1
    return (minima + 0.5) / fps


def beat_alignment(kinematic, music, sigma=BEAT_SIGMA):
    """Mean over music beat times of exp(-d^2 / (2 sigma^2)), d = distance to the nearest kinematic beat."""
    music, kinematic = np.asarray(music, dtype=float), np.asarray(kinematic, dtype=float)
    if len(music) == 0:
        raise ValueError("no music beats to align with")
    if len(kinematic) == 0:
        return 0.0
    d = np.abs(music[:, None] - kinematic[None, :]).min(axis=1)
    return float(np.exp(-d ** 2 / (2 * sigma ** 2)).mean())


def freeze_fraction(pred, truth, fps, threshold=FREEZE_SPEED):
    """Share of the 1 s windows where the truth moves (median joint speed >= threshold) and pred does not."""
    p, t = window_speeds(pred, fps, np.median), window_speeds(truth, fps, np.median)
    moving = t >= threshold
    if not moving.any():
        raise ValueError("the ground truth never moves: nothing to detect a freeze against")
    return float((p[moving] < threshold).mean())


def quiet_energy(pred, truth, rms, fps):
    """Mean joint speed of pred over truth's in the quietest third of the 1 s windows (by mean rms)."""
    p, t = window_speeds(pred, fps), window_speeds(truth, fps)
    size = int(round(fps))
    loudness = np.asarray(rms)[:len(p) * size].reshape(len(p), size).mean(axis=1)
    quiet = loudness <= np.quantile(loudness, 1 / 3)
    return float(p[quiet].mean() / t[quiet].mean())


def forward_kinematics(rest, rotation_vectors_degrees):
    """Positions (frames, 14, 3) of the rest pose (14, 3) with each joint turned by its rotation
    vector (frames, 14, 3, degrees, in joint-local axes aligned with the character's at rest)."""
    rotvec = np.deg2rad(np.asarray(rotation_vectors_degrees, dtype=np.float64))
    frames = len(rotvec)
    local = Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_matrix().reshape(frames, len(JOINTS), 3, 3)
    world, positions = np.zeros_like(local), np.zeros((frames, len(JOINTS), 3))
    for j, (_, parent, _) in enumerate(JOINT_TABLE):
        if parent < 0:
            world[:, j], positions[:, j] = local[:, j], rest[j]
        else:
            world[:, j] = world[:, parent] @ local[:, j]
            positions[:, j] = positions[:, parent] + world[:, parent] @ (rest[j] - rest[parent])
    return positions - positions[:, JOINT_INDEX["Hips"]][:, None]


def procedural_rotations(audio: Path, cli=None):
    """cadenza-cli gestures' per-frame rotation vectors (frames, 14, 3) in degrees, at 100 frames/s."""
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "gestures.csv"
        proc = subprocess.run([str(cli or default_cli()), "gestures", str(audio), "--out", str(out), "--fps", "100",
                               "--no-model", "--quiet"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"cadenza-cli gestures {audio} failed ({proc.returncode}): {proc.stderr.strip()[-2000:]}")
        header = out.read_text().split("\n", 1)[0].split(",")
        values = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    columns = [header.index(f"{name}_{axis}") for name in JOINTS for axis in "xyz"]
    return values[:, columns].reshape(len(values), len(JOINTS), 3)


class Unscale:
    def __init__(self, scaler):
        self.low, self.high = np.asarray(scaler["min"]), np.asarray(scaler["max"])

    def __call__(self, y):
        return (np.asarray(y, dtype=np.float64) + 1.0) / 2.0 * (self.high - self.low) + self.low

    def scale(self, metres):
        span = self.high - self.low
        return np.where(span > 0, 2.0 * (metres - self.low) / np.where(span > 0, span, 1.0) - 1.0, 0.0)


def test_segments(data):
    """[(record, x scaled, y scaled, raw take features)] of the un-augmented held-out segments."""
    out, takes = [], {}
    for record, x, y in data["segments"]:
        if record["split"] == "test" and record["variant"] == "original":
            take = data["manifest"]["takes"][record["take"]]["dir"]
            if take not in takes:
                takes[take] = load_take(Path(take))
            arrays, _ = takes[take]
            out.append((record, x, y, arrays["features"][record["start"]:record["end"]], Path(take)))
    if not out:
        raise SystemExit("the training set has no held-out segments")
    return out


def constant_poses(data):
    """The still baselines in metres (42,), fitted on the training split only (training_frames):
    {'mean pose': the mean (cadenza-gru's rest pose), 'median pose': the per-joint geometric median}."""
    unscale, frames = Unscale(data["scaler"]["joints"]), training_frames(data)
    return {"mean pose": unscale(frames.mean(axis=0)),
            "median pose": unscale(geometric_median(frames, data["scaler"]["joints"]))}


def evaluate(data, checkpoints, cli=None):
    """{name: metrics} and {name: [positions per test segment]} for the baselines and each checkpoint."""
    fps = data["manifest"]["fps"]
    unscale = Unscale(data["scaler"]["joints"])
    features = data["manifest"]["features"]
    segments = test_segments(data)
    truth = [unscale(y) for _, _, y, _, _ in segments]
    constants = constant_poses(data)
    rest = constants["mean pose"]
    outputs = {name: [np.repeat(pose[None], len(t), axis=0) for t in truth] for name, pose in constants.items()}
    rotations = {}
    procedural = []
    for record, _, _, _, take in segments:
        if take not in rotations:
            _, meta = load_take(take)
            rotations[take] = (procedural_rotations(take / "audio.wav", cli), meta["pairing"]["feature_offset_frames"])
        rot, offset = rotations[take]
        procedural.append(forward_kinematics(rest.reshape(len(JOINTS), 3),
                                             rot[record["start"] + offset:record["end"] + offset]).reshape(-1, COORDS))
    outputs["procedural"] = procedural
    seconds = {}
    for checkpoint in checkpoints:
        model, meta = load_model(checkpoint)
        index = [features.index(c) for c in meta["channels"]]
        started = time.perf_counter()
        with torch.no_grad():
            outputs[meta["name"]] = [unscale(model(torch.tensor(x[None, :, index]), meta["rest"])[0].numpy())
                                     for _, x, _, _, _ in segments]
        seconds[meta["name"]] = time.perf_counter() - started
    beat, rms = features.index("beat"), features.index("rms")
    truth_acc = np.mean([mean_derivative(t, fps, 2) for t in truth])
    truth_jerk = np.mean([mean_derivative(t, fps, 3) for t in truth])
    music_beats = [np.flatnonzero(raw[:, beat] > 0.5) / fps for _, _, _, raw, _ in segments]
    results = {}
    smoothed = [gaussian_filter1d(t, REFERENCE_SMOOTHING * fps, axis=0) for t in truth]
    for name, positions in [("ground truth", truth), ("ground truth, smoothed", smoothed), *outputs.items()]:
        acc = np.mean([mean_derivative(p, fps, 2) for p in positions])
        jerk = np.mean([mean_derivative(p, fps, 3) for p in positions])
        frames = sum(len(p) for p in positions)
        results[name] = {
            "mse_scaled": float(sum(((unscale.scale(p) - unscale.scale(t)) ** 2).mean() * len(p) for p, t in zip(positions, truth)) / frames),
            "ape_m": float(sum(ape(p, t) * len(p) for p, t in zip(positions, truth)) / frames),
            "acceleration": float(acc), "acceleration_ratio": float(acc / truth_acc),
            "jerk": float(jerk), "jerk_ratio": float(jerk / truth_jerk),
            "beat_alignment": float(np.mean([beat_alignment(kinematic_beats(p, fps), b) for p, b in zip(positions, music_beats)])),
            "freeze": float(np.mean([freeze_fraction(p, t, fps) for p, t in zip(positions, truth)])),
            "quiet_energy": float(np.mean([quiet_energy(p, t, raw[:, rms], fps) for p, t, (_, _, _, raw, _) in zip(positions, truth, segments)])),
        }
    context = {"fps": fps, "segments": [r["source_seconds"] for r, *_ in segments], "frames": sum(len(t) for t in truth),
               "music_beats": int(sum(len(b) for b in music_beats)), "inference_seconds": seconds}
    return results, outputs, truth, context


COLUMNS = [("mse_scaled", "MSE (scaled)", "{:.4f}"), ("ape_m", "APE (m)", "{:.4f}"),
           ("acceleration", "acc. (m/s²)", "{:.3f}"), ("acceleration_ratio", "acc. ratio", "{:.2f}"),
           ("jerk", "jerk (m/s³)", "{:.1f}"), ("jerk_ratio", "jerk ratio", "{:.2f}"),
           ("beat_alignment", "beat align", "{:.3f}"), ("freeze", "freeze", "{:.2f}"), ("quiet_energy", "quiet energy", "{:.2f}")]


def table(results):
    lines = ["| model | " + " | ".join(title for _, title, _ in COLUMNS) + " |", "| --- |" + " ---: |" * len(COLUMNS)]
    for name, metrics in results.items():
        lines.append(f"| {name} | " + " | ".join(fmt.format(metrics[key]) for key, _, fmt in COLUMNS) + " |")
    return "\n".join(lines)


def plot(outputs, truth, fps, out_dir: Path, improved, thesis):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = [n for n in ("procedural", thesis, improved) if n in outputs]
    coords = [("LeftHand", 1), ("RightHand", 2), ("Head", 0)]
    t = np.arange(len(truth[0])) / fps
    fig, axes = plt.subplots(len(coords), 1, figsize=(8, 6), sharex=True)
    for ax, (joint, axis) in zip(axes, coords):
        column = JOINT_INDEX[joint] * 3 + axis
        ax.plot(t, truth[0][:, column], color="black", lw=1.5, label="ground truth")
        for name in shown:
            ax.plot(t, outputs[name][0][:, column], lw=1, label=name)
        ax.set_ylabel(f"{joint}.{'xyz'[axis]} (m)")
    axes[0].legend(fontsize=7, ncol=4, loc="upper right")
    axes[-1].set_xlabel("seconds into the first held-out segment")
    fig.tight_layout()
    paths = [out_dir / "eval-trajectories.png"]
    with replacing(paths[0], ".png") as temporary:
        fig.savefig(temporary, dpi=72, format="png")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(t[1:], joint_speed(truth[0], fps), color="black", lw=1.5, label="ground truth")
    for name in shown:
        ax.plot(t[1:], joint_speed(outputs[name][0], fps), lw=1, label=name)
    ax.axhline(FREEZE_SPEED, color="grey", ls=":", lw=1, label="freeze threshold")
    ax.set_ylabel("mean joint speed (m/s)")
    ax.set_xlabel("seconds into the first held-out segment")
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    paths.append(out_dir / "eval-speed.png")
    with replacing(paths[1], ".png") as temporary:
        fig.savefig(temporary, dpi=72, format="png")
    plt.close(fig)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    parser.add_argument("--dataset", type=Path, default=REPO / "build" / "dataset" / "pianist")
    parser.add_argument("--models", type=Path, default=REPO / "build" / "models", help="folder of training.train checkpoints")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "evaluation")
    parser.add_argument("--plots", type=Path, help="folder for the PNG plots (default: --out)")
    args = parser.parse_args(argv)
    data = load_set(args.dataset)
    checkpoints = [args.models / f"{name}.pt" for name in MODELS if (args.models / f"{name}.pt").exists()]
    if not checkpoints:
        raise SystemExit(f"no checkpoints in {args.models}: train with python3 -m training.train")
    results, outputs, truth, context = evaluate(data, checkpoints)
    plots = plot(outputs, truth, context["fps"], args.plots or args.out, MODELS[-1], "thesis-lstm64-PBR")
    markdown = table(results)
    write_json(args.out / "evaluation.json", {"dataset": str(args.dataset), "context": context, "results": results,
                                              "plots": [str(p) for p in plots]})
    with replacing(args.out / "evaluation.md", ".md") as temporary:
        temporary.write_text(markdown + "\n")
    print(markdown)
    print(f"held out: {context['segments']} s ({context['frames']} frames, {context['music_beats']} music beats); "
          f"plots: {', '.join(map(str, plots))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
