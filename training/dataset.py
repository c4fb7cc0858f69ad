"""One command from a recording to a training set. Runs on the host (the machine that has
tools/cadenza): MediaPipe pose needs a Python 3.9-3.12, so it runs in a venv this script makes, and
everything else runs in the toolchain root through `tools/cadenza exec`.

    python3 -m training.dataset pianist                          # the musicalgestures pianist, fetched
    python3 -m training.dataset video MY.mp4 --name me           # your own performer
    python3 -m training.dataset video MY.mp4 --audio MY.wav      # ... with separately recorded audio
    python3 -m training.dataset bvh TAKE.bvh --audio TAKE.wav
    python3 -m training.dataset positions TAKE.csv --audio TAKE.wav --fps 100
    python3 -m training.dataset c3d TAKE.c3d --audio TAKE.wav
    python3 -m training.dataset sarasua RECORDING_DIR

Each writes build/dataset/takes/NAME/ (the take, training.take) and then build/dataset/NAME/ (the
training set, training.preprocess); MediaPipe's output goes to build/dataset/pose/NAME/; `--takes-only` stops after the take, and
`python3 -m training.dataset combine TAKE_DIR... --name ALL` makes one set from several takes.
"""

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

from .fetch import download_package, extract_pianist

REPO = Path(__file__).resolve().parent.parent
CACHE = Path(os.environ.get("CADENZA_CACHE") or Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "cadenza")
MEDIAPIPE = "mediapipe==0.10.21"
POSE_PYTHONS = ("python3.12", "python3.11", "python3.10", "python3.9")


def run(command, **kwargs):
    print("+", " ".join(map(str, command)), flush=True)
    subprocess.run([str(c) for c in command], check=True, **kwargs)


def in_root(*command):
    """Runs a command in the toolchain root (the repository is mounted at the same path there)."""
    run([REPO / "tools" / "cadenza", "exec", *command], cwd=REPO)


def _python_succeeds(python, code):
    return subprocess.run([str(python), "-c", code], capture_output=True).returncode == 0


def pose_python() -> Path:
    """The pose venv's Python, made on first use with a host Python that mediapipe 0.10.21 supports."""
    venv = CACHE / "pose-venv"
    python = venv / "bin" / "python"
    wanted = MEDIAPIPE.split("==")[1]
    if python.exists() and _python_succeeds(python, f"import mediapipe; assert mediapipe.__version__ == {wanted!r}"):
        return python
    supported = "import sys; assert (3, 9) <= sys.version_info[:2] <= (3, 12)"
    candidates = [os.environ.get("CADENZA_POSE_PYTHON"), sys.executable, *map(shutil.which, POSE_PYTHONS)]
    host = next((p for p in candidates if p and _python_succeeds(p, supported)), None)
    if not host:
        raise SystemExit(f"MediaPipe pose needs Python 3.9-3.12 for {MEDIAPIPE}; found none (tried this Python and "
                         f"{', '.join(POSE_PYTHONS)}); set CADENZA_POSE_PYTHON=/path/to/python3.x")
    run([host, "-m", "venv", "--clear", venv])
    run([python, "-m", "pip", "install", "-q", MEDIAPIPE])
    return python


def c3d_as_csv(c3d: Path, out: Path) -> Path:
    """Converts a C3D file to a positions CSV in the pose venv, where pip can install `c3d`."""
    python = pose_python()
    if not _python_succeeds(python, "import c3d"):
        run([python, "-m", "pip", "install", "-q", "c3d"])
    run([python, "-m", "training.adapters.c3d_file", c3d, out], cwd=REPO)
    return out


def extract_pose(video: Path, pose_dir: Path):
    if (pose_dir / "pose.json").exists() and (pose_dir / "pose.json").stat().st_mtime >= video.stat().st_mtime:
        print(f"pose of {video} already in {pose_dir}")
        return
    run([pose_python(), "-m", "training.pose_extract", video, pose_dir], cwd=REPO)


def within_checkout(path: Path, sources: Path) -> Path:
    """`path` itself if it lies inside the repository, else a copy in `sources`: the toolchain root
    sees only the repository (bind-mounted), not the rest of the host's files."""
    path = path.resolve()
    if not path.exists():
        raise SystemExit(f"{path} does not exist")
    if path.is_relative_to(REPO):
        return path
    copy = sources / path.name
    if not copy.exists() or copy.stat().st_mtime < path.stat().st_mtime:
        print(f"copying {path} to {copy} (the toolchain root sees only the repository)")
        sources.mkdir(parents=True, exist_ok=True)
        if path.is_dir():
            shutil.rmtree(copy, ignore_errors=True)
            shutil.copytree(path, copy)
        else:
            shutil.copy2(path, copy)
    return copy


def build_cli():
    """The features CLI the takes are analysed with (the debug variant, which tools/cadenza test builds too)."""
    in_root("scons", "-Q", f"-j{os.cpu_count() or 2}", "build/template_debug/cadenza-cli")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    sub = parser.add_subparsers(dest="kind", required=True)
    parsers = {"pianist": sub.add_parser("pianist", help="fetch musicalgestures' pianist.avi (GPL-3.0) and use it"),
               "video": sub.add_parser("video", help="a video of a performer, with its audio")}
    parsers["video"].add_argument("source", type=Path)
    parsers["video"].add_argument("--audio", type=Path, help="audio recorded separately (default: the video's own)")
    for kind in ("pianist", "video"):
        parsers[kind].add_argument("--min-visibility", type=float, default=0.3,
                                   help="landmarks less visible than this count as missing (default 0.3)")
    parsers["video"].add_argument("--mirrored", action="store_true", help="the video is a mirror image (a selfie camera)")
    for kind in ("bvh", "positions", "c3d"):
        parsers[kind] = sub.add_parser(kind)
        parsers[kind].add_argument("source", type=Path)
        parsers[kind].add_argument("--audio", type=Path, required=True)
        parsers[kind].add_argument("--fps", type=float, help="frame rate (positions files only)")
        parsers[kind].add_argument("--scale", type=float, help="metres per file unit (default: from the body's size)")
    parsers["sarasua"] = sub.add_parser("sarasua", help="a recording folder of the Sarasua et al. layout")
    parsers["sarasua"].add_argument("source", type=Path)
    parsers["combine"] = sub.add_parser("combine", help="one training set from several take folders")
    parsers["combine"].add_argument("source", type=Path, nargs="+")
    for p in parsers.values():
        p.add_argument("--name", help="name of the take / set (default: from the source)")
        p.add_argument("--out", type=Path, default=REPO / "build" / "dataset")
        p.add_argument("--takes-only", action="store_true", help="make the take, not the training set")
        if p is not parsers["combine"]:
            p.add_argument("--frame-rate", type=int, default=100,
                           help="frames per second of the take and training set (default 100, the rate the models step "
                                "at; the pose is upsampled by a cubic spline); 0 keeps the recording's own rate")
        p.add_argument("--preprocess", nargs=argparse.REMAINDER, default=[],
                       help="options passed on to training.preprocess (must come last)")
    args = parser.parse_args(argv)
    out = args.out.resolve()
    if not out.is_relative_to(REPO):
        raise SystemExit(f"--out {out} must be inside the repository ({REPO}): the toolchain root sees only it")
    if args.kind == "combine":
        takes = [within_checkout(t, out / "takes") for t in args.source]
        name = args.name or "combined"
    else:
        name = args.name or ("pianist" if args.kind == "pianist" else args.source.stem)
        take = out / "takes" / name
        build_cli()
        rate = ["--frame-rate", args.frame_rate] if args.frame_rate else []
        sources = out / "sources"
        if args.kind in ("pianist", "video"):
            if args.kind == "pianist":
                video = media = extract_pianist(download_package(CACHE / "downloads"), sources / "pianist.avi")
            else:
                video = args.source.resolve()
                media = within_checkout(args.audio or args.source, sources)
            pose = out / "pose" / name
            extract_pose(video, pose)
            in_root("python3", "-m", "training.takes", "video", pose, media, "--out", take, *rate,
                    "--min-visibility", args.min_visibility, *(["--mirrored"] if getattr(args, "mirrored", False) else []))
        elif args.kind == "sarasua":
            in_root("python3", "-m", "training.takes", "sarasua", within_checkout(args.source, sources), "--out", take, *rate)
        else:
            kind, motion = args.kind, within_checkout(args.source, sources)
            if kind == "c3d":
                kind, motion = "positions", c3d_as_csv(motion, out / "converted" / f"{name}.csv")
            in_root("python3", "-m", "training.takes", kind, motion, within_checkout(args.audio, sources),
                    "--out", take, *rate, *(["--fps", args.fps] if args.fps else []), *(["--scale", args.scale] if args.scale else []))
        takes = [take]
    if not args.takes_only:
        in_root("python3", "-m", "training.preprocess", *takes, "--out", out / name, *args.preprocess)
    return 0


if __name__ == "__main__":
    sys.exit(main())
