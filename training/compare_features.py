#!/usr/bin/env python3
"""Checks that two builds of the feature engine give the same features: a reference CLI (say, main's)
against this tree's, on a set of synthetic and sampled recordings.

    tools/cadenza exec python3 training/compare_features.py --reference PATH/TO/cadenza-cli [--cli PATH]

The trained models depend on the feature values, so a speed-up must leave them as they are. For every
file, in the CLI's default mode (100 frames/s, causal deltas) and in the thesis's (60 frames/s, centred
deltas), both CLIs analyse the file and every channel is compared. A channel's difference is measured
against its typical range (its 0.1-99.9 percentile span over all the files, 1 where that is 0); the
check fails, exiting 1, when any difference exceeds --tolerance (1e-5) of it or the frame counts differ.
It also says how many outputs are identical to the bit.

The audio (build/compare/audio, made once): the validation's synthetic band at 44.1 kHz (stereo, with
a second part of its own in the right channel) and at 48 kHz, a melody at 22.05 kHz, pink noise bursts
at 96 kHz, clicks over digital silence, the band as 24-bit and 32-bit float WAV and as FLAC and, where
FluidSynth is usable, the FluidR3 band and cello and piano melodies and Traumerei rendered by the
build's build/tools/cadenza-render.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

sys.path.insert(0, str(REPO))  # run as a script, the repository is not on the path
from training import validate_features as V  # noqa: E402  the validation's material and engine call
from training.engine_features import render_midi  # noqa: E402


def write_audio(path: Path, y: np.ndarray, sr: int, subtype: str) -> None:
    import soundfile

    soundfile.write(str(path), np.clip(y, -1.0, 1.0), sr, subtype=subtype)


def make_audio(work: Path) -> list[Path]:
    work.mkdir(parents=True, exist_ok=True)
    done = work / "done"
    if done.exists():
        return [work / name for name in done.read_text().split()]
    rng = np.random.default_rng(31)
    files = []

    def add(name, y, sr, subtype="PCM_16"):
        path = work / name
        write_audio(path, y, sr, subtype)
        files.append(path)

    def band(sr, seconds, swing=0.62, drift=0.03):
        beats = V.tempo_curve_beats(seconds, float(rng.uniform(90, 130)), drift, 40.0)
        return V.synth_band(sr, V.band_score(beats, rng, swing=swing, duration=seconds), seconds, rng)

    left, right = band(44100, 30.0), band(44100, 30.0, swing=0.5)
    add("band_44100_stereo.wav", np.stack([left, right], 1), 44100)
    y48 = band(48000, 30.0, drift=0.0)
    add("band_48000.wav", y48, 48000)
    add("band_48000_24bit.wav", y48, 48000, "PCM_24")
    add("band_48000_float.wav", y48, 48000, "FLOAT")
    add("band_48000.flac", y48, 48000, "PCM_16")
    notes = V.random_melody(rng, 20.0)
    add("melody_22050.wav", V.synth_melody(22050, notes, rng, 20.0, "string"), 22050)
    add("pink_bursts_96000.wav", V.pink_bursts(96000, 10.0, rng), 96000)
    clicks, _ = V.click_track(44100, 120.0, 20.0, rng, noise_db=None)
    add("clicks_digital_silence_44100.wav", clicks, 44100)
    if V.fluidsynth_usable():
        score = V.band_score(V.tempo_curve_beats(30.0, 96.0, 0.0, 40.0), rng, swing=0.5, duration=30.0)
        add("band_fluidr3_44100.wav", V.sampled_band(44100, score, 30.0, rng), 44100)
        for name, program, low, high in (("cello", 42, 38, 64), ("piano", 0, 45, 84)):
            nn = V.random_melody(rng, 20.0, low, high)
            add(f"melody_fluidr3_{name}_44100.wav", V.sampled_melody(44100, nn, 20.0, program, rng), 44100)
        traumerei = work / "traumerei_48000.wav"
        render_midi(REPO / "godot_project" / "demo" / "music" / "traumerei.mid", traumerei, rate=48000)
        files.append(traumerei)
    done.write_text("\n".join(p.name for p in files) + "\n")
    return files


def features(cli: Path, audio: Path, out: Path, fps: int, delta: str) -> tuple[np.ndarray, list[str]]:
    subprocess.run([str(cli), "features", str(audio), "--out", str(out), "--fps", str(fps), "--delta", delta,
                    "--quiet"], check=True)
    schema = json.loads(out.with_name(out.stem + ".schema.json").read_text())
    return np.load(out), [c["name"] for c in schema["channels"]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, required=True, help="the CLI whose features are the reference")
    parser.add_argument("--cli", type=Path, default=REPO / "build" / "template_release" / "cadenza-cli")
    parser.add_argument("--tolerance", type=float, default=1e-5, help="of each channel's typical range")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "compare")
    args = parser.parse_args(argv)
    files = make_audio(args.out / "audio")
    results = []  # (file, mode, reference, candidate)
    for audio in files:
        for fps, delta in ((100, "causal"), (60, "centred")):
            ref, names = features(args.reference, audio, args.out / "reference.npy", fps, delta)
            new, new_names = features(args.cli, audio, args.out / "candidate.npy", fps, delta)
            assert names == new_names, f"{audio.name}: the channels differ"
            results.append((audio.name, f"{fps} fps {delta}", ref, new))
    pooled = np.concatenate([r[2] for r in results])
    span = np.percentile(pooled, 99.9, axis=0) - np.percentile(pooled, 0.1, axis=0)
    span = np.where(span > 0, span, 1.0)
    worst = np.zeros(len(names))
    failed, identical = [], 0
    for name, mode, ref, new in results:
        if ref.shape != new.shape:
            failed.append(f"{name}, {mode}: {len(ref)} frames, against {len(new)}")
            continue
        identical += ref.tobytes() == new.tobytes()
        relative = np.max(np.abs(new.astype(np.float64) - ref) / span, axis=0, initial=0.0)
        worst = np.maximum(worst, relative)
        for c in np.flatnonzero(relative > args.tolerance):
            failed.append(f"{name}, {mode}: {names[c]} differs by {relative[c]:.3g} of its range")
    print(f"compare_features: {len(results)} outputs ({len(files)} files x 2 modes) of {args.cli} against "
          f"{args.reference}; {identical} identical to the bit")
    order = np.argsort(-worst)
    print("largest differences, relative to the channel's range: " +
          ", ".join(f"{names[c]} {worst[c]:.2g}" for c in order[:5]))
    for line in failed:
        print("  FAIL " + line)
    print("features unchanged" if not failed else f"{len(failed)} differences over {args.tolerance:g}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
