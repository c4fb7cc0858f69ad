"""How closely a character's motion follows the music: beat alignment against random frames, the
correlation of motion speed with onset density and loudness, frozen windows and jerk.

    python3 -m training.coupling --music AUDIO --notes MUSIC.mid [--profile NAME] [--no-model] [--json OUT]
    python3 -m training.coupling --music MUSIC.mid [--path file|live] [--profile NAME] [--no-model] [--json OUT]
    python3 -m training.coupling --joints MOTION.npy --notes MUSIC.mid [--fps 30] [--json OUT]

With --music, the motion is the node's own: tools/node_motion.gd runs the real Godot (headless) with a
MusicGestureModifier3D on Cadenza's canonical humanoid (procedural gestures and the learned model
blended as the node blends them; --no-model for the procedural gestures alone) and reads the 14
joint positions of every frame back. --path says how the music reaches the node:
- audio (for AUDIO, .wav, .ogg or .mp3): the node's bake of the stream, analysed by the feature engine;
- file (the default for a .mid): the node's bake of the MIDI file, its notes through the symbolic
  analysis (beats from the notes' timing);
- live: the MIDI file played to the node with midi_input on, each event through
  Input.parse_input_event at its own time, game time stepped by hand at --fps.
With --joints, MOTION.npy holds joint positions, (frames, 14, 3) or (frames, 42) in metres, in the
order of training.skeleton.JOINTS, at --fps.
The music's note onsets come from MUSIC.mid (--notes; for MIDI --music, the file itself) through the
project's feature engine (`cadenza-cli features --fps 100`: the `onset` flag and `onset_strength`,
velocity / 127, of the symbolic analysis), so they are the notes the music was played or rendered from.

The figures (issue 13's definitions; frames at --fps, 30 unless said):
- BA, beat alignment: kinematic beats are the strict local minima of the mean joint speed (central
  differences, so a frame's speed is the speed at that frame) smoothed
  with a Gaussian of 2 frames; music events are the note onsets, merged within 50 ms (a chord is
  one event); BA is the mean over kinematic beats of exp(-d^2 / (2 * 3^2)), d the distance in frames
  to the nearest event. The same for as many uniformly random frames, 1000 draws (a fixed seed): their
  mean and sd, and z = (BA - mean) / sd, how far the motion is from motion that ignores the music.
  (So many, because with 20 the sd is off by up to a sixth by the seed, and z with it: 2.6 to 3.5
  for one motion on dense notes, tests/python/test_coupling.py.)
- r(speed, density): Pearson correlation over whole 1 s windows of the mean joint speed with the
  number of merged onsets. r(speed, velocity): over the windows that have notes, of the mean joint
  speed with the mean velocity of their onsets (a window without notes has no velocity: counting it
  as 0 would let rests, still and silent, stand for soft playing). r(density, velocity), the
  music's own correlation of the two over those windows, says how far one can stand in for the other.
  velocity sd: the sd of those windows' mean velocity (of 127); under VELOCITY_VARIES_SD (10) the
  piece is played at about one dynamic, and r(speed, velocity) is not judged.
- frozen: the share of whole 2 s windows of the performance (those that start before its last
  onset: the silence after the last note rings out is rest, not a freeze) whose mean speed is
  under 0.1 x the median frame speed.
- jerk: the mean norm of the third finite difference, m/s^3 (training.motion.mean_derivative).
"""

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d

from .atomic import write_json
from .engine_features import REPO, engine_features
from .motion import frame_speed, mean_derivative, window_means

SPEED_SMOOTHING_FRAMES = 2.0
MERGE_SECONDS = 0.05
BEAT_SIGMA_FRAMES = 3.0
RANDOM_DRAWS = 1000
CORRELATION_WINDOW = 1.0  # s
FROZEN_WINDOW = 2.0  # s
FROZEN_SHARE_OF_MEDIAN = 0.1
EVENT_FRAME_RATE = 100  # the engine's analysis rate for the notes
# r(speed, velocity) says something only where the loudness varies: the windows' mean velocity must
# spread by at least this sd (of 127). Below it (a piece played at one dynamic) a low r is no fault.
VELOCITY_VARIES_SD = 10.0


def merge_onsets(times, velocities, within=MERGE_SECONDS):
    """Onsets (seconds, ascending) merged into events: an onset less than `within` after the first of
    the current event joins it. Returns (event times, event velocities: the loudest onset's)."""
    times, velocities = np.asarray(times, dtype=float), np.asarray(velocities, dtype=float)
    event_times, event_velocities = [], []
    for time, velocity in zip(times, velocities):
        if event_times and time - event_times[-1] < within:
            event_velocities[-1] = max(event_velocities[-1], velocity)
        else:
            event_times.append(time)
            event_velocities.append(velocity)
    return np.array(event_times), np.array(event_velocities)


def kinematic_beat_frames(speed, smoothing=SPEED_SMOOTHING_FRAMES):
    """Frame indices of the strict local minima of the smoothed speed."""
    s = gaussian_filter1d(np.asarray(speed, dtype=float), smoothing)
    return np.flatnonzero((s[1:-1] < s[:-2]) & (s[1:-1] < s[2:])) + 1


def alignment(frames, event_frames, sigma=BEAT_SIGMA_FRAMES):
    """Mean over `frames` of exp(-d^2 / (2 sigma^2)), d the distance to the nearest event frame."""
    frames, event_frames = np.asarray(frames, dtype=float), np.sort(np.asarray(event_frames, dtype=float))
    if len(frames) == 0 or len(event_frames) == 0:
        return 0.0
    right = np.clip(np.searchsorted(event_frames, frames), 0, len(event_frames) - 1)
    left = np.clip(right - 1, 0, len(event_frames) - 1)
    d = np.minimum(np.abs(frames - event_frames[left]), np.abs(frames - event_frames[right]))
    return float(np.exp(-d ** 2 / (2 * sigma ** 2)).mean())


def beat_alignment(speed, event_frames, draws=RANDOM_DRAWS, seed=0):
    """BA of the kinematic beats, the mean and sd of BA for as many random frames, and z."""
    beats = kinematic_beat_frames(speed)
    ba = alignment(beats, event_frames)
    rng = np.random.default_rng(seed)
    random = np.array([alignment(rng.uniform(0, len(speed), len(beats)), event_frames) for _ in range(draws)])
    sd = float(random.std(ddof=1))
    return {"ba": ba, "random_mean": float(random.mean()), "random_sd": sd,
            "z": (ba - float(random.mean())) / sd if sd > 0 else 0.0, "kinematic_beats": int(len(beats))}


def pearson(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) < 3 or a.std() <= 1e-9 * np.abs(a).mean() or b.std() <= 1e-9 * np.abs(b).mean():
        return 0.0  # no variation (to rounding): nothing follows anything
    return float(np.corrcoef(a, b)[0, 1])


def coupling(positions, fps, onset_times, onset_velocities):
    """Every figure of the module docstring for joint positions at `fps` and the music's onsets."""
    positions = np.asarray(positions, dtype=float)
    if len(positions) < 4 * fps:
        raise ValueError(f"{len(positions)} frames at {fps} fps: too short to judge (4 s at least)")
    if not np.isfinite(positions).all():
        raise ValueError("the motion has non-finite positions")
    times, velocities = merge_onsets(onset_times, onset_velocities)
    if len(times) == 0:
        raise ValueError("the music has no note onsets")
    speed = frame_speed(positions, fps)
    result = beat_alignment(speed, times * fps)

    window = int(round(CORRELATION_WINDOW * fps))
    windows = len(speed) // window
    index = np.floor(times * fps / window).astype(int)
    inside = index < windows
    density = np.bincount(index[inside], minlength=windows)
    velocity_sum = np.bincount(index[inside], weights=velocities[inside], minlength=windows)
    mean_velocity = np.divide(velocity_sum, density, out=np.zeros(windows), where=density > 0)
    window_speed = window_means(speed, window)
    result["r_speed_density"] = pearson(window_speed, density)
    with_notes = density > 0
    result["r_speed_velocity"] = pearson(window_speed[with_notes], mean_velocity[with_notes])
    # The music's own, over the same windows: where note rate and loudness go together, either
    # correlation helps the other.
    result["r_density_velocity"] = pearson(density[with_notes], mean_velocity[with_notes])
    result["velocity_sd"] = float(np.std(mean_velocity[with_notes]) * 127.0)

    frozen_windows = window_means(speed, int(round(FROZEN_WINDOW * fps)))
    frozen_windows = frozen_windows[: max(1, int(np.ceil(times[-1] / FROZEN_WINDOW)))]
    median = np.median(speed)
    result["frozen_share"] = float((frozen_windows < FROZEN_SHARE_OF_MEDIAN * median).mean()) if median > 0 else 1.0
    result["mean_speed"] = float(speed.mean())
    result["jerk"] = mean_derivative(positions, fps, 3)
    result["events"] = int(len(times))
    return result


def midi_onsets(midi: Path, cli: Path | None = None):
    """(times in s, velocities 0..1) of the note onsets of a MIDI file, from the engine's symbolic
    analysis at 100 frames/s (frame k holds the notes before k / 100 s: a note shows at most 10 ms late)."""
    with tempfile.TemporaryDirectory() as tmp:
        values, schema = engine_features(midi, Path(tmp) / "notes.npy", EVENT_FRAME_RATE, cli)
    channels = [channel["name"] for channel in schema["channels"]]
    onset = values[:, channels.index("onset")] > 0.5
    frames = np.flatnonzero(onset)
    return frames / EVENT_FRAME_RATE, values[frames, channels.index("onset_strength")]


PATHS = ("audio", "file", "live")


def is_midi(music: Path) -> bool:
    return Path(music).suffix.lower() in (".mid", ".midi")


def node_motion(music: Path, fps: int = 30, profile: str = "normal", model: str | None = None,
                path: str | None = None, dynamics: str | None = None):
    """(frames, 14, 3) joint positions the node makes for `music` on `path` (audio for a stream,
    file or live for a MIDI file; None: audio or file) with tools/node_motion.gd in the real Godot
    ($GODOT, else godot on PATH); model None is the demo's default, "none" no model; dynamics
    "relative" or "absolute" overrides the preset's."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "motion.f32"
        command = [os.environ.get("GODOT", "godot"), "--headless", "--audio-driver", "Dummy", "--path",
                   str(REPO / "godot_project"), "-s", str(REPO / "tools" / "node_motion.gd"), "--",
                   str(Path(music).resolve()), str(out), "--fps", str(fps), "--profile", profile]
        command += ["--path", path] if path else []
        command += ["--dynamics", dynamics] if dynamics else []
        proc = subprocess.run(command + (["--model", model] if model else []), capture_output=True, text=True)
        errors = [line for line in (proc.stdout + proc.stderr).splitlines()
                  if line.startswith(("ERROR", "SCRIPT ERROR", "node_motion:"))]
        if proc.returncode != 0 or errors or not out.exists():
            raise RuntimeError(f"the node's bake of {music} failed ({proc.returncode}):\n" + "\n".join(errors[-20:]))
        return np.fromfile(out, dtype=np.float32).reshape(-1, 14, 3)


def load_positions(path: Path):
    positions = np.load(path)
    if positions.ndim == 2 and positions.shape[1] == 42:
        positions = positions.reshape(len(positions), 14, 3)
    if positions.ndim != 3 or positions.shape[1:] != (14, 3):
        raise ValueError(f"{path}: shape {positions.shape}; expected (frames, 14, 3) or (frames, 42)")
    return positions


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    motion = parser.add_mutually_exclusive_group(required=True)
    motion.add_argument("--music", type=Path, help="music the node moves to (.wav, .ogg, .mp3, .mid)")
    motion.add_argument("--joints", type=Path, help="joint positions (frames, 14, 3) .npy")
    parser.add_argument("--path", choices=PATHS,
                        help="how the music reaches the node, with --music (default: audio, or file for MIDI)")
    parser.add_argument("--notes", type=Path, help="the MIDI file the music plays (default: a MIDI --music)")
    parser.add_argument("--fps", type=int, default=30, help="frame rate (default 30)")
    parser.add_argument("--profile", default="normal", help="the node's preset, with --music (default normal)")
    parser.add_argument("--no-model", action="store_true", help="procedural gestures alone, with --music")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args(argv)
    midi = args.music is not None and is_midi(args.music)
    if args.path and (not args.music or (args.path == "audio") == midi):
        parser.error(f"--path {args.path} is for " + ("audio --music" if args.path == "audio" else "a MIDI --music"))
    notes = args.notes or (args.music if midi else None)
    if notes is None:
        parser.error("--notes MUSIC.mid is needed (the notes the audio or the motion plays)")
    try:
        positions = (node_motion(args.music, args.fps, args.profile, "none" if args.no_model else None, args.path)
                     if args.music else load_positions(args.joints))
        result = coupling(positions, args.fps, *midi_onsets(notes))
    except (OSError, ValueError, RuntimeError) as error:
        print(f"coupling: {error}", file=sys.stderr)
        return 2
    print(f"BA {result['ba']:.3f} (random {result['random_mean']:.3f} +- {result['random_sd']:.3f}, "
          f"z {result['z']:+.1f}, {result['kinematic_beats']} kinematic beats, {result['events']} events)")
    print(f"r(speed, onset density) {result['r_speed_density']:+.2f}, "
          f"r(speed, onset velocity) {result['r_speed_velocity']:+.2f} "
          f"(the music's r(density, velocity) {result['r_density_velocity']:+.2f})")
    print(f"frozen 2 s windows {result['frozen_share']:.0%}, mean speed {result['mean_speed'] * 1000:.1f} mm/s, "
          f"jerk {result['jerk']:.1f} m/s^3")
    if args.json:
        write_json(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
