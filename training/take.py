"""A take: one recording's canonical joints paired frame by frame with the feature engine's frames.

On disk, a take is a folder:
  take.npz   joints (frames, 14, 3) float32, metres, Godot axes, as recorded (not yet hip-centred),
             NaN on invalid frames; valid (frames,) bool; features (frames, channels) float32 from
             cadenza-cli; time (frames,) float64 seconds of each frame in the source.
  take.json  fps, joint and feature names, the feature schema, where it came from, and the reports
             of the steps that made it (mapping, gaps, pairing).
  audio.wav  the audio the features were computed from (time-stretch augmentation re-analyses it).
  features.npy, features.schema.json  the CLI's own output.
"""

import json
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from .atomic import replacing_dir, save_npz, write_json
from .engine_features import engine_features, extract_audio, pair_frames, stream_start_times
from .gaps import runs
from .skeleton import JOINTS


def resample_frames(values, valid, positions, cubic=False):
    """Values at fractional frame `positions`, by linear interpolation between the neighbouring
    frames or (`cubic`) by a cubic spline through each run of valid frames (scipy's CubicSpline,
    not-a-knot ends: continuous velocity and acceleration, passes through every frame); either way
    a new frame is valid only if both neighbours are, and no curve bridges an invalid frame.
    values: (frames, ...)."""
    values = np.asarray(values, dtype=np.float64)
    positions = np.asarray(positions, dtype=np.float64)
    if cubic:
        out = np.full((len(positions),) + values.shape[1:], np.nan)
        new_valid = np.zeros(len(positions), dtype=bool)
        for start, end in runs(valid):
            inside = (positions >= start) & (positions <= end - 1)
            if end - start >= 2:
                out[inside] = CubicSpline(np.arange(start, end), values[start:end], axis=0)(positions[inside])
            else:
                out[inside] = values[start]
            new_valid |= inside
        return out, new_valid
    lower = np.clip(np.floor(positions).astype(int), 0, len(values) - 1)
    upper = np.clip(lower + 1, 0, len(values) - 1)
    weight = (positions - lower).reshape((-1,) + (1,) * (values.ndim - 1))
    exact = weight.reshape(-1) == 0
    # on an exact frame the neighbour after it may be invalid (NaN): leave it out of the sum
    out = np.where(weight > 0, values[lower] * (1 - weight) + values[upper] * weight, values[lower])
    inside = (positions >= 0) & (positions <= len(values) - 1)
    new_valid = inside & valid[lower] & (valid[upper] | exact)
    out[~new_valid] = np.nan
    return out, new_valid


def build_take(out_dir: Path, joints, valid, pose_fps: float, media: Path, source: dict, cli=None,
               pose_start: float | None = None, frame_rate: int | None = None) -> dict:
    """Pairs joints (frames, 14, 3) sampled at `pose_fps` with the features of `media`'s audio and
    writes the take folder. Frame rates that are not whole numbers are resampled to the nearest one
    (the CLI takes whole frames per second). `frame_rate` (e.g. 100, the rate the models step at)
    resamples the pose to that rate with a cubic spline (`resample_frames`) and has the CLI analyse
    at it. `pose_start` is when pose frame 0 is in `media`'s timeline (default: the video stream's
    start time, 0 for an audio file)."""
    joints, valid = np.asarray(joints, dtype=np.float64), np.asarray(valid, dtype=bool)
    if joints.ndim != 3 or joints.shape[1:] != (len(JOINTS), 3) or valid.shape != joints.shape[:1]:
        raise ValueError(f"expected joints (frames, {len(JOINTS)}, 3) and valid (frames,), got {joints.shape}, {valid.shape}")
    if not np.isfinite(joints[valid]).all():
        raise ValueError("joints marked valid contain NaN or infinity")
    fps = int(frame_rate or round(pose_fps))
    if fps < 1:
        raise ValueError(f"frame rate {fps} must be a whole number of frames per second >= 1")
    if abs(fps - pose_fps) > 1e-3:  # BVH frame times like 0.0083333 are whole rates
        duration_frames = (len(joints) - 1) * fps / pose_fps
        joints, valid = resample_frames(joints, valid, np.arange(int(duration_frames + 1e-9) + 1) * pose_fps / fps,
                                        cubic=frame_rate is not None)
    with replacing_dir(out_dir) as staging:
        starts = stream_start_times(media)
        if "audio" not in starts:
            raise ValueError(f"{media} has no audio stream")
        pose_start = starts.get("video", 0.0) if pose_start is None else pose_start
        audio = extract_audio(media, staging / "audio.wav")
        features, schema = engine_features(audio, staging / "features.npy", fps, cli)
        pose_index, feature_index, pairing = pair_frames(len(joints), len(features), fps, pose_start, starts["audio"])
        joints, valid = joints[pose_index], valid[pose_index]
        save_npz(staging / "take.npz", joints=joints.astype(np.float32), valid=valid,
                 features=features[feature_index].astype(np.float32), time=pose_start + pose_index / fps)
        meta = {
            "fps": fps, "frames": int(len(joints)), "valid_frames": int(valid.sum()),
            "joints": list(JOINTS), "features": [c["name"] for c in schema["channels"]],
            "feature_schema": {k: v for k, v in schema.items() if k != "source"},
            "source": source, "pairing": pairing,
            "pose_resampling": None if abs(fps - pose_fps) <= 1e-3 else
            {"from_fps": pose_fps, "to_fps": fps, "method": "cubic spline per valid run" if frame_rate else "linear"},
        }
        write_json(staging / "take.json", meta)
    return meta


def load_take(take_dir: Path):
    """(arrays dict, meta dict) of a take folder."""
    take_dir = Path(take_dir)
    with np.load(take_dir / "take.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return arrays, json.loads((take_dir / "take.json").read_text())
