"""Makes a take folder (training.take) from one recording, in the toolchain root's Python:

    python3 -m training.takes video POSE_DIR MEDIA --out TAKE_DIR      (MediaPipe output of training.pose_extract)
    python3 -m training.takes bvh FILE.bvh AUDIO --out TAKE_DIR
    python3 -m training.takes positions FILE.csv|.tsv AUDIO --fps N --out TAKE_DIR
    python3 -m training.takes c3d FILE.c3d AUDIO --out TAKE_DIR
    python3 -m training.takes sarasua RECORDING_DIR --out TAKE_DIR

training.dataset runs these for you; see training/README.md.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .mediapipe_joints import map_pose
from .take import build_take


def video_take(pose_dir: Path, media: Path, out: Path, min_visibility: float, max_gap: int, mirrored_video=False, cli=None,
               frame_rate=None):
    pose = json.loads((pose_dir / "pose.json").read_text())
    joints, valid, report = map_pose(np.load(pose_dir / "world.npy"), np.load(pose_dir / "visibility.npy"),
                                     min_visibility, max_gap, mirrored_video)
    source = {"kind": "video", "media": str(media), "pose": {k: v for k, v in pose.items() if k != "mean_visibility"},
              "mapping": report, "min_visibility": min_visibility, "max_gap_frames": max_gap}
    return build_take(out, joints, valid, pose["fps"], media, source, cli, frame_rate=frame_rate)


def motion_take(kind: str, motion: Path, media: Path, out: Path, fps: float | None, scale: float | None = None, cli=None,
                frame_rate=None):
    from . import adapters

    joints, valid, motion_fps, report = adapters.load(kind, motion, fps, scale)
    return build_take(out, joints, valid, motion_fps, media, {"kind": kind, "motion": str(motion),
                                                                "media": str(media), "adapter": report}, cli,
                      pose_start=0.0, frame_rate=frame_rate)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="kind", required=True)
    video = sub.add_parser("video", help="MediaPipe landmarks from training.pose_extract + the video's audio")
    video.add_argument("pose_dir", type=Path)
    video.add_argument("media", type=Path, help="the video (or a separate audio file) the pose came from")
    video.add_argument("--min-visibility", type=float, default=0.3)
    video.add_argument("--max-gap", type=int, default=8, help="longest gap filled by interpolation, frames")
    video.add_argument("--mirrored", action="store_true", help="the video is a mirror image (a selfie camera)")
    for kind in ("bvh", "positions", "c3d"):
        p = sub.add_parser(kind)
        p.add_argument("motion", type=Path)
        p.add_argument("media", type=Path, help="the audio (or video with audio) recorded with the motion")
        p.add_argument("--fps", type=float, help="frame rate (positions files only; BVH and C3D carry theirs)")
        p.add_argument("--scale", type=float, help="metres per file unit (default: read from the body's size)")
    sarasua = sub.add_parser("sarasua", help="one recording folder of the Sarasua et al. 2017 layout")
    sarasua.add_argument("recording", type=Path)
    for p in sub.choices.values():
        p.add_argument("--out", type=Path, required=True)
        p.add_argument("--frame-rate", type=int, help="frames per second of the take: the pose is resampled to it by "
                       "a cubic spline and the CLI analyses at it (default: the recording's own rate)")
    args = parser.parse_args(argv)
    if args.kind == "video":
        meta = video_take(args.pose_dir, args.media, args.out, args.min_visibility, args.max_gap, args.mirrored,
                          frame_rate=args.frame_rate)
    elif args.kind == "sarasua":
        from .adapters.sarasua import SARASUA_FPS, recording_files

        motion, media = recording_files(args.recording)
        kind = "c3d" if motion.suffix.lower() == ".c3d" else "positions"
        meta = motion_take(kind, motion, media, args.out, SARASUA_FPS if kind == "positions" else None,
                           frame_rate=args.frame_rate)
    else:
        meta = motion_take(args.kind, args.motion, args.media, args.out, args.fps, args.scale, frame_rate=args.frame_rate)
    report = meta["source"].get("mapping") or meta["source"].get("adapter")
    print(f"{args.out}: {meta['frames']} frames at {meta['fps']} fps, {meta['valid_frames']} valid; "
          f"{'mapping' if args.kind == 'video' else 'adapter'} {report}; pairing {meta['pairing']}")
    if meta["valid_frames"] < meta["frames"]:
        print(f"warning: {meta['frames'] - meta['valid_frames']} frames are invalid (gaps too long to interpolate); "
              "segments and slices leave them out", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
