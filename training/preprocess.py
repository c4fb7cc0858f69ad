"""Takes -> a training set, as in Bogaers (2020) section 3.2.3, split by time and augmented.

    python3 -m training.preprocess TAKE_DIR... --out DATASET_DIR   (in the toolchain root)

1. Hip-centred: every frame's joints relative to its Hips joint (Hips becomes 0; legs are not part
   of the 14 joints).
2. Split by time: each take is cut into blocks of `segment_seconds`; a seeded choice of
   `test_fraction` of them is held out. Train blocks lose `gap_seconds` at every border with a test
   block, so no training frame lies within the gap of a test frame. Invalid frames (long pose gaps)
   split blocks into segments; no slice crosses one.
3. Augmentation, training segments only: time-stretch at each rate r (the take's audio is played r
   times faster with ffmpeg's atempo and re-analysed by cadenza-cli, since beat, tempo, onset and
   delta channels cannot be resampled; the pose is resampled by a cubic spline to the same frame
   clock), and a left/right mirror of every training segment (Left*/Right* swapped, X negated;
   the music is unchanged).
4. Min-max scaling to [-1, 1] per feature channel and per joint coordinate, fitted on the training
   segments (with their augmentations) only; test frames are scaled with it and may fall outside.
   A channel or coordinate that never varies in training (Hips after centring) scales to 0.
5. Slices of `slice_seconds` (the thesis: 100 frames at 100 Hz, one second) inside each segment.

Writes to DATASET_DIR: train.npz and test.npz (x (slices, frames, channels), y (slices, frames, 42),
segment and start of each slice), frames.npz (every segment's scaled frames: x, y, segment),
scaler.json, manifest.json (segments, names, frame rate, provenance). See training/README.md.
"""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from .atomic import replacing_dir, save_npz, write_json
from .engine_features import engine_features, extract_audio
from .gaps import runs
from .skeleton import COORDINATE_NAMES, JOINT_INDEX, JOINTS, mirror_left_right
from .take import load_take, resample_frames


def hip_centred(joints):
    return joints - joints[:, JOINT_INDEX["Hips"]][:, None, :]


def split_by_time(valid, segment_frames, gap_frames, test_fraction, rng):
    """Segments (start, end, split) of one take: blocks of `segment_frames`, a share held out for
    test, `gap_frames` trimmed off every train block where it borders a test block, then cut at
    invalid frames."""
    frames = len(valid)
    blocks = [(s, min(s + segment_frames, frames)) for s in range(0, frames, segment_frames)]
    test_count = int(round(len(blocks) * test_fraction))
    if test_fraction > 0 and len(blocks) >= 2:
        test_count = min(max(test_count, 1), len(blocks) - 1)
    test_blocks = set(rng.choice(len(blocks), size=test_count, replace=False).tolist()) if test_count else set()
    segments = []
    for i, (start, end) in enumerate(blocks):
        split = "test" if i in test_blocks else "train"
        if split == "train":
            if i > 0 and i - 1 in test_blocks:
                start += gap_frames
            if i + 1 < len(blocks) and i + 1 in test_blocks:
                end -= gap_frames
        for run_start, run_end in runs(valid[start:end]) if end > start else []:
            segments.append((start + run_start, start + run_end, split))
    return segments


class MinMaxScaler:
    """Per-column min-max scaling to [-1, 1]; constant columns map to 0."""

    def __init__(self, minimum, maximum):
        self.minimum, self.maximum = np.asarray(minimum, dtype=np.float64), np.asarray(maximum, dtype=np.float64)

    @classmethod
    def fit(cls, values):
        values = np.asarray(values, dtype=np.float64)
        if not np.isfinite(values).all():
            raise ValueError("cannot fit a scaler on NaN or infinite values")
        return cls(values.min(axis=0), values.max(axis=0))

    def transform(self, values):
        span = self.maximum - self.minimum
        scaled = 2.0 * (np.asarray(values, dtype=np.float64) - self.minimum) / np.where(span > 0, span, 1.0) - 1.0
        return np.where(span > 0, scaled, 0.0)

    def inverse(self, scaled):
        return (np.asarray(scaled, dtype=np.float64) + 1.0) / 2.0 * (self.maximum - self.minimum) + self.minimum

    def to_json(self, names):
        return {"names": list(names), "min": self.minimum.tolist(), "max": self.maximum.tolist()}


def stretched_take(take_dir, arrays, meta, rate, cli=None):
    """The take played `rate` times faster: features re-analysed from time-stretched audio by the
    CLI, joints resampled at original frame k * rate (cubic spline). Returns (joints, valid, features, frames of the
    stretched take per original frame)."""
    fps = meta["fps"]
    with tempfile.TemporaryDirectory() as scratch:
        audio = extract_audio(Path(take_dir) / "audio.wav", Path(scratch) / "stretched.wav", tempo=rate)
        features, _ = engine_features(audio, Path(scratch) / "stretched.npy", fps, cli)
    offset = meta["pairing"]["feature_offset_frames"] + meta["pairing"]["pose_frames_dropped_start"]
    frames = int(np.floor((len(arrays["joints"]) - 1) / rate)) + 1
    joints, valid = resample_frames(arrays["joints"], arrays["valid"], np.arange(frames) * rate, cubic=True)
    feature_index = np.round((offset / rate) + np.arange(frames)).astype(int)
    keep = feature_index < len(features)
    return joints[keep], valid[keep], features[feature_index[keep]], 1.0 / rate


def build_dataset(take_dirs, out_dir, segment_seconds=10.0, test_fraction=0.2, gap_seconds=1.0,
                  slice_seconds=1.0, stretch_rates=(0.9, 1.1), mirror=True, seed=0, cli=None):
    """Writes the training set of `take_dirs` to `out_dir` (see the module's doc); returns its manifest."""
    rng = np.random.default_rng(seed)
    takes = [(Path(d), *load_take(d)) for d in take_dirs]
    if not takes:
        raise ValueError("no takes given")
    fps, feature_names = takes[0][2]["fps"], takes[0][2]["features"]
    for take_dir, _, meta in takes:
        if meta["fps"] != fps or meta["features"] != feature_names:
            raise ValueError(f"{take_dir}: frame rate or feature channels differ from {takes[0][0]}")
    slice_frames = int(round(slice_seconds * fps))
    pieces = []  # (segment record, joints (n, 14, 3) hip-centred, features (n, channels))
    for take_id, (take_dir, arrays, meta) in enumerate(takes):
        joints, features = hip_centred(arrays["joints"].astype(np.float64)), arrays["features"].astype(np.float64)
        segments = split_by_time(arrays["valid"], int(round(segment_seconds * fps)), int(round(gap_seconds * fps)),
                                 test_fraction, rng)
        variants = [("original", joints, features, segments, 1.0)]
        for rate in stretch_rates:
            s_joints, s_valid, s_features, scale = stretched_take(take_dir, arrays, meta, rate, cli)
            s_segments = []
            for start, end, split in segments:
                if split == "train":
                    lo, hi = int(np.ceil(start * scale)), int(np.floor((end - 1) * scale)) + 1
                    s_segments += [(lo + a, lo + b, split) for a, b in runs(s_valid[lo:min(hi, len(s_valid))])]
            variants.append((f"stretch{rate:g}", hip_centred(s_joints), s_features, s_segments, scale))
        for name, v_joints, v_features, v_segments, scale in variants:
            for start, end, split in v_segments:
                segment_joints = v_joints[start:end]
                flips = [False, True] if mirror and split == "train" else [False]
                for flipped in flips:
                    record = {"take": take_id, "split": split, "variant": name + ("+mirror" if flipped else ""),
                              "start": start, "end": end,
                              "source_seconds": [round(start / scale / fps, 4), round(end / scale / fps, 4)]}
                    pieces.append((record, mirror_left_right(segment_joints) if flipped else segment_joints,
                                   v_features[start:end]))
    train = [p for p in pieces if p[0]["split"] == "train"]
    if not train:
        raise ValueError("the split left no training frames")
    feature_scaler = MinMaxScaler.fit(np.concatenate([f for _, _, f in train]))
    joint_scaler = MinMaxScaler.fit(np.concatenate([j.reshape(len(j), -1) for _, j, _ in train]))
    scaled = [(record, joint_scaler.transform(j.reshape(len(j), -1)).astype(np.float32),
               feature_scaler.transform(f).astype(np.float32)) for record, j, f in pieces]
    with replacing_dir(out_dir) as staging:
        for split in ("train", "test"):
            xs, ys, segment_ids, starts = [], [], [], []
            for segment_id, (record, y, x) in enumerate(scaled):
                if record["split"] != split:
                    continue
                for start in range(0, len(y) - slice_frames + 1, slice_frames):
                    xs.append(x[start:start + slice_frames])
                    ys.append(y[start:start + slice_frames])
                    segment_ids.append(segment_id)
                    starts.append(start)
            save_npz(staging / f"{split}.npz",
                     x=np.asarray(xs, dtype=np.float32).reshape(-1, slice_frames, len(feature_names)),
                     y=np.asarray(ys, dtype=np.float32).reshape(-1, slice_frames, len(COORDINATE_NAMES)),
                     segment=np.asarray(segment_ids, dtype=np.int32), start=np.asarray(starts, dtype=np.int32))
        save_npz(staging / "frames.npz", x=np.concatenate([x for _, _, x in scaled]),
                 y=np.concatenate([y for _, y, _ in scaled]),
                 segment=np.concatenate([np.full(len(y), i, dtype=np.int32) for i, (_, y, _) in enumerate(scaled)]))
        train_frames = sum(len(j) for _, j, _ in train)
        write_json(staging / "scaler.json", {
            "range": [-1.0, 1.0], "fitted_on": f"training segments with their augmentations ({train_frames} frames)",
            "features": feature_scaler.to_json(feature_names), "joints": joint_scaler.to_json(COORDINATE_NAMES)})
        manifest = {
            "fps": fps, "slice_frames": slice_frames, "joints": list(JOINTS), "coordinates": list(COORDINATE_NAMES),
            "features": feature_names, "feature_schema": takes[0][2]["feature_schema"],
            "hip_centred": "per frame", "axes": "metres before scaling; Godot: Y up, character faces +Z, left +X",
            "split": {"segment_seconds": segment_seconds, "test_fraction": test_fraction, "gap_seconds": gap_seconds,
                      "seed": seed},
            "augmentation": {"stretch_rates": list(stretch_rates), "mirror": mirror},
            "takes": [{"dir": str(d), "source": m["source"], "frames": m["frames"]} for d, _, m in takes],
            "segments": [record for record, _, _ in scaled],
            "counts": {split: {"segments": sum(r["split"] == split for r, _, _ in scaled),
                               "frames": sum(len(y) for r, y, _ in scaled if r["split"] == split)} for split in ("train", "test")},
        }
        write_json(staging / "manifest.json", manifest)
    return manifest


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("takes", type=Path, nargs="+", help="take folders (training.take)")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--segment-seconds", type=float, default=10.0)
    parser.add_argument("--test-fraction", type=float, default=0.2)
    parser.add_argument("--gap-seconds", type=float, default=1.0)
    parser.add_argument("--slice-seconds", type=float, default=1.0)
    parser.add_argument("--stretch", type=float, nargs="*", default=[0.9, 1.1], help="time-stretch rates (none: no stretch)")
    parser.add_argument("--no-mirror", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    manifest = build_dataset(args.takes, args.out, args.segment_seconds, args.test_fraction, args.gap_seconds,
                             args.slice_seconds, tuple(args.stretch), not args.no_mirror, args.seed)
    print(f"{args.out}: {manifest['counts']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
