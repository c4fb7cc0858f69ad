"""Music features from the project's own feature engine, through its CLI (`cadenza-cli features`),
and their pairing with pose frames. Features are never computed in Python.

Audio is taken from a video (or any audio file) with ffmpeg, optionally time-stretched with ffmpeg's
`atempo` (pitch kept), and analysed at the pose frame rate: feature frame k stands for the instant
k / fps and uses only the audio before it (the schema JSON beside the .npy says so).
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np

from .atomic import replacing

REPO = Path(__file__).resolve().parent.parent


def default_cli() -> Path:
    """CADENZA_CLI, else the newest built cadenza-cli (release or debug)."""
    if os.environ.get("CADENZA_CLI"):
        return Path(os.environ["CADENZA_CLI"])
    built = [p for p in (REPO / "build" / v / "cadenza-cli" for v in ("template_release", "template_debug")) if p.exists()]
    if not built:
        raise FileNotFoundError("no cadenza-cli built: run `tools/cadenza build` (or set CADENZA_CLI)")
    return max(built, key=lambda p: p.stat().st_mtime)


RENDER_TOOL = REPO / "build" / "tools" / "cadenza-render"


def render_midi(midi: Path, out: Path, rate: int | None = None):
    """A MIDI file played into a WAV by the build machine's renderer (FluidSynth, FluidR3; not shipped),
    at 44.1 kHz or `rate`."""
    _run([RENDER_TOOL, midi, "--out", out, "--quiet", *(["--rate", rate] if rate else [])],
         f"rendering {Path(midi).name}")


def _run(command, what):
    proc = subprocess.run([str(c) for c in command], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{what} failed ({proc.returncode}): {' '.join(map(str, command))}\n{proc.stderr.strip()[-2000:]}")
    return proc.stdout


def stream_start_times(media: Path) -> dict:
    """{'video': seconds, 'audio': seconds} start times of the first stream of each kind (ffprobe)."""
    out = _run(["ffprobe", "-v", "error", "-show_entries", "stream=codec_type,start_time", "-of", "json", media], "ffprobe")
    starts = {}
    for stream in json.loads(out).get("streams", []):
        kind, start = stream.get("codec_type"), stream.get("start_time")
        if kind in ("video", "audio") and kind not in starts:
            starts[kind] = float(start) if start not in (None, "N/A") else 0.0
    return starts


def extract_audio(media: Path, wav: Path, tempo: float = 1.0) -> Path:
    """The first audio stream of `media` as 16-bit WAV; `tempo` > 1 plays it faster (pitch kept)."""
    if not 0.5 <= tempo <= 2.0:
        raise ValueError(f"tempo {tempo} is outside ffmpeg atempo's 0.5..2.0")
    with replacing(wav, ".wav") as temporary:
        _run(["ffmpeg", "-v", "error", "-nostdin", "-y", "-i", media, "-vn", "-map", "0:a:0",
              *(["-filter:a", f"atempo={tempo:.6f}"] if tempo != 1.0 else []), "-c:a", "pcm_s16le", temporary],
             f"ffmpeg (audio of {media})")
    return wav


def engine_features(audio: Path, out: Path, fps: int, cli: Path | None = None):
    """Runs `cadenza-cli features AUDIO --out OUT --fps FPS`; returns (values (frames, channels), schema)."""
    cli = cli or default_cli()
    _run([cli, "features", audio, "--out", out, "--fps", str(fps), "--quiet"], f"cadenza-cli features {audio}")
    schema = json.loads(out.with_name(out.stem + ".schema.json").read_text())
    values = np.load(out)
    if values.shape != (schema["frames"], len(schema["channels"])):
        raise RuntimeError(f"{out}: shape {values.shape} disagrees with its schema")
    return values, schema


def pair_frames(pose_frames: int, feature_frames: int, fps: int, pose_start: float = 0.0, audio_start: float = 0.0):
    """Indices (pose_index, feature_index) of the frames both have, pose frame i at pose_start + i/fps
    and feature frame k at audio_start + k/fps (nearest frame), and what was dropped at each end."""
    offset = int(round((pose_start - audio_start) * fps))  # feature frame of pose frame 0
    first = max(0, -offset)
    last = min(pose_frames, feature_frames - offset)
    if last <= first:
        raise ValueError(f"pose ({pose_frames} frames from {pose_start:.3f} s) and audio ({feature_frames} frames "
                         f"from {audio_start:.3f} s) do not overlap")
    pose_index = np.arange(first, last)
    return pose_index, pose_index + offset, {
        "feature_offset_frames": offset, "pose_frames_dropped_start": int(first),
        "pose_frames_dropped_end": int(pose_frames - last),
        "feature_frames_unused": int(feature_frames - (last - first))}
