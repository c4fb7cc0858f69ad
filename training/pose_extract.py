"""MediaPipe Pose on every frame of a video: 33 landmarks in MediaPipe's 3D world coordinates.

Runs under a Python that has `mediapipe==0.10.21` (3.9-3.12; training.dataset makes the venv):

    python -m training.pose_extract VIDEO OUT_DIR

Writes to OUT_DIR: world.npy (frames, 33, 3) float32, metres, MediaPipe's world axes (origin between
the hips, x to the image's right, y down, z away from the camera), NaN where no pose was found;
visibility.npy (frames, 33) float32, NaN likewise; image.npy (frames, 33, 3) normalised image
coordinates; pose.json with the frame rate, size, counts and timing. Landmark names are the person's
left and right as MediaPipe labels them for an unmirrored camera image.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .atomic import save_npy, write_json

LANDMARK_COUNT = 33


def extract(video: Path, out_dir: Path, model_complexity: int = 1) -> dict:
    import cv2
    import mediapipe as mp

    capture = cv2.VideoCapture(str(video))
    if not capture.isOpened():
        raise RuntimeError(f"cannot open video {video}")
    fps = capture.get(cv2.CAP_PROP_FPS)
    if not fps or fps <= 0:
        raise RuntimeError(f"{video} reports no frame rate")
    world, image, visibility = [], [], []
    started = time.perf_counter()
    with mp.solutions.pose.Pose(static_image_mode=False, model_complexity=model_complexity,
                                smooth_landmarks=True, enable_segmentation=False) as pose:
        while True:
            ok, frame = capture.read()
            if not ok:
                break
            result = pose.process(cv2.cvtColor(frame, cv2.COLOR_BGR2RGB))
            if result.pose_world_landmarks is None:
                world.append(np.full((LANDMARK_COUNT, 3), np.nan))
                image.append(np.full((LANDMARK_COUNT, 3), np.nan))
                visibility.append(np.full(LANDMARK_COUNT, np.nan))
                continue
            world.append([(p.x, p.y, p.z) for p in result.pose_world_landmarks.landmark])
            image.append([(p.x, p.y, p.z) for p in result.pose_landmarks.landmark])
            visibility.append([p.visibility for p in result.pose_world_landmarks.landmark])
        width, height = int(capture.get(cv2.CAP_PROP_FRAME_WIDTH)), int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT))
    capture.release()
    seconds = time.perf_counter() - started
    if not world:
        raise RuntimeError(f"{video}: no frame could be decoded")
    world = np.asarray(world, dtype=np.float32)
    visibility = np.asarray(visibility, dtype=np.float32)
    found = ~np.isnan(visibility[:, 0])
    save_npy(out_dir / "world.npy", world)
    save_npy(out_dir / "image.npy", np.asarray(image, dtype=np.float32))
    save_npy(out_dir / "visibility.npy", visibility)
    report = {
        "video": str(video), "fps": fps, "width": width, "height": height, "frames": len(world),
        "frames_with_pose": int(found.sum()), "seconds": round(seconds, 2),
        "frames_per_second_processed": round(len(world) / seconds, 1),
        "mediapipe": mp.__version__, "model_complexity": model_complexity,
        "mean_visibility": [round(float(v), 3) for v in np.nanmean(visibility, axis=0)] if found.any() else None,
    }
    write_json(out_dir / "pose.json", report)
    return report


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("video", type=Path)
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--model-complexity", type=int, default=1, choices=(0, 1),
                        help="0 lite or 1 full (the models mediapipe 0.10.21 ships; 2 would be downloaded)")
    args = parser.parse_args(argv)
    report = extract(args.video, args.out_dir, args.model_complexity)
    print(json.dumps({k: v for k, v in report.items() if k != "mean_visibility"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
