#!/usr/bin/env python3
"""Benchmarks Cadenza's feature engine against the thesis's librosa pipeline on the same audio.

    tools/cadenza exec python3 training/benchmark_features.py [--minutes 10] [--out build/benchmark]
        [--baseline-cli PATH] [--no-librosa]

Prints figures; it is not a test and asserts nothing. In one run, on one synthesised piece of music:

  - the C++ engine through the release CLI (`cadenza-cli features`, every feature on, 100 frames/s):
    wall and CPU time of a run over the whole file minus a run over its first second, so process
    start, aubio's set-up and file opening cancel out (decoding the WAV and writing the .npy stay in);
    the best of --repeats runs. Timed twice: as it runs (its two threads on the machine's cores), and
    pinned to one core (Linux), both threads on it: what one core spends on the audio, without
    what two busy threads cost each other on cores that share a physical core or its caches. From that: cost per 10 ms frame (us), offline real-time factor (by wall
    clock: the CLI analyses a file on two threads; and by CPU time), and the share of one core a live
    stream at the file's rate (48 kHz by default) takes: CPU seconds per second of audio. With
    --baseline-cli, another build (say, main's, or the engine before a change) is timed the same way,
    the builds taking turns.
  - with `benchmark-features` (built beside the CLI), timed the same way, taking turns with the CLI:
    aubio's own objects on the same audio (the engine's input stage, then aubio_onset, aubio_tempo,
    aubio_pitch "yinfast" per hop and aubio_pvoc + aubio_mfcc + centroid + specflux per frame, the
    analyses the engine's units reproduce) on one thread; and the engine as a live stream runs it,
    push() 512 sample frames at a time, for the live stream's share of a core (the CLI's offline
    analysis transforms eight windows at a time, a live stream one). CPU times add up both of the
    CLI's threads, so each is what one core spends on the audio.
  - the thesis's pipeline, librosa: load (resampled to 22050 Hz, librosa.load's default), MFCC x16 with
    40 mel bands, their delta, RMS, beat_track, and pitch with pyin (and, as the cheap alternative, yin),
    all at 100 frames/s. pyin is slow, so the librosa side runs on the first --librosa-seconds (60 by
    default) and is scaled linearly to the whole length; the output says so. numba-compiled parts are
    warmed up on 2 s of audio first, which is not timed. --no-librosa leaves it out.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

sys.path.insert(0, str(REPO))  # run as a script, the repository is not on the path
from training import validate_features as V  # noqa: E402  the validation's material and engine call


def make_music(path: Path, sr: int, seconds: float, seed: int = 7) -> None:
    """Minutes of the validation's synthetic band (drums, bass, chords, lead, swing, drift), made one
    minute at a time with a fresh seed and tempo so the audio does not repeat."""
    if path.exists():
        import wave

        with wave.open(str(path)) as w:
            if w.getframerate() == sr and w.getnframes() == int(seconds * sr):
                return
    rng = np.random.default_rng(seed)
    parts = []
    left = seconds
    while left > 0:
        d = min(60.0, left)
        beats = V.tempo_curve_beats(d, float(rng.uniform(85, 135)), 0.03, 40.0)
        score = V.band_score(beats, rng, swing=float(rng.choice([0.5, 0.58, 0.62])), duration=d)
        parts.append(V.synth_band(sr, score, d, rng))
        left -= d
    y = np.concatenate(parts)[: int(seconds * sr)]
    V.write_wav(path, y, sr)


def excerpt(src: Path, dst: Path, seconds: float) -> None:
    import wave

    with wave.open(str(src)) as r:
        params = r.getparams()
        frames = r.readframes(int(seconds * params.framerate))
    with wave.open(str(dst), "wb") as w:
        w.setparams(params)
        w.writeframes(frames)


ONE_CORE = "features, one core"  # the CLI's mode pinned to one core


def run_command(program: tuple[Path, str], wav: Path, out: Path) -> list[str]:
    """The command that analyses `wav`: (a CLI, "features" or ONE_CORE) or (benchmark-features, "aubio"
    or "live")."""
    path, mode = program
    if mode in ("features", ONE_CORE):
        return [str(path), "features", str(wav), "--out", str(out), "--quiet"]
    return [str(path), mode, str(wav)]


def timed_cli(cli: tuple[Path, str], wav: Path, out: Path) -> tuple[float, float]:
    """(wall s, CPU s of the child) of one run of `cli` on `wav`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    # One core: the lowest of those this process may run on.
    pin = (lambda: os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})) if cli[1] == ONE_CORE else None
    subprocess.run(run_command(cli, wav, out), check=True, stdout=subprocess.DEVNULL, preexec_fn=pin)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def bench_engines(clis: list[tuple[Path, str]], long_wav: Path, short_wav: Path, work: Path, repeats: int) -> list[dict]:
    """Times each CLI on both files, the CLIs taking turns, so that a busy machine slows them alike."""
    runs = [{"long": [], "short": []} for _ in clis]
    for cli in clis:
        timed_cli(cli, short_wav, work / "warm.npy")  # page cache, dynamic loader
    for _ in range(repeats):
        for cli, r in zip(clis, runs):
            r["short"].append(timed_cli(cli, short_wav, work / "short.npy"))
            r["long"].append(timed_cli(cli, long_wav, work / "long.npy"))
    for name in ("warm", "short", "long"):
        for suffix in (".npy", ".schema.json"):
            (work / (name + suffix)).unlink(missing_ok=True)
    engines = []
    for cli, r in zip(clis, runs):
        best = {k: (min(w for w, _ in v), min(c for _, c in v)) for k, v in r.items()}
        engines.append({"cli": " ".join(map(str, cli)), "runs": r, "wall": best["long"][0] - best["short"][0],
                        "cpu": best["long"][1] - best["short"][1], "short_wall": best["short"][0],
                        "long_wall": best["long"][0]})
    return engines


def bench_librosa(wav: Path, seconds: float, sr: int, fps: int) -> dict:
    import librosa

    hop = int(round(sr / fps))
    warm = np.random.default_rng(0).standard_normal(2 * sr).astype(np.float32) * 0.1
    librosa.beat.beat_track(y=warm, sr=sr, hop_length=hop)
    librosa.pyin(warm, fmin=65.4, fmax=2093.0, sr=sr, hop_length=hop)
    librosa.yin(warm, fmin=65.4, fmax=2093.0, sr=sr, hop_length=hop)
    librosa.feature.mfcc(y=warm, sr=sr, n_mfcc=16, n_mels=40, hop_length=hop)

    steps = {}

    def step(name, fn):
        w0, c0 = time.perf_counter(), time.process_time()
        value = fn()
        steps[name] = {"wall": time.perf_counter() - w0, "cpu": time.process_time() - c0}
        return value

    y, _ = step("load + resample", lambda: librosa.load(str(wav), sr=sr, duration=seconds))
    mfcc = step("mfcc x16 (40 mel)", lambda: librosa.feature.mfcc(y=y, sr=sr, n_mfcc=16, n_mels=40, hop_length=hop))
    step("mfcc delta", lambda: librosa.feature.delta(mfcc, width=5))
    step("rms", lambda: librosa.feature.rms(y=y, hop_length=hop))
    step("beat_track", lambda: librosa.beat.beat_track(y=y, sr=sr, hop_length=hop))
    step("pyin", lambda: librosa.pyin(y, fmin=65.4, fmax=2093.0, sr=sr, hop_length=hop))
    step("yin", lambda: librosa.yin(y, fmin=65.4, fmax=2093.0, sr=sr, hop_length=hop))
    return {"seconds": len(y) / sr, "sr": sr, "hop": hop, "steps": steps}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", type=Path, default=REPO / "build" / "template_release" / "cadenza-cli")
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--sr", type=int, default=48000, help="sample rate of the audio (and the live stream)")
    parser.add_argument("--librosa-seconds", type=float, default=60.0,
                        help="how much of the audio the librosa pipeline runs on (scaled to the whole)")
    parser.add_argument("--librosa-sr", type=int, default=22050, help="rate librosa.load resamples to")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline-cli", type=Path,
                        help="another build's CLI (say, main's) to time alongside, taking turns with --cli")
    parser.add_argument("--helper", type=Path, default=REPO / "build" / "template_release" / "benchmark-features",
                        help="the program that runs aubio's own objects and the live engine (none: left out)")
    parser.add_argument("--no-librosa", action="store_true", help="leave the librosa pipeline out")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "benchmark")
    args = parser.parse_args(argv)
    if not args.cli.exists():
        print(f"benchmark_features: no CLI at {args.cli}; build it with "
              "tools/cadenza build target=template_release", file=sys.stderr)
        return 1
    out = args.out if args.out.is_absolute() else Path.cwd() / args.out
    out.mkdir(parents=True, exist_ok=True)
    total = args.minutes * 60.0
    long_wav, short_wav = out / f"music_{args.sr}.wav", out / f"music_{args.sr}_1s.wav"
    print(f"benchmark_features: {args.minutes:g} min of synthetic music at {args.sr} Hz in {long_wav}")
    t0 = time.perf_counter()
    make_music(long_wav, args.sr, total)
    excerpt(long_wav, short_wav, 1.0)
    print(f"  audio ready ({time.perf_counter() - t0:.1f} s)")

    helped = args.helper.exists()
    if not helped:
        print(f"  (no {args.helper}: aubio's own objects and the live engine left out)")
    pinned = hasattr(os, "sched_setaffinity")
    builds = [args.cli] + ([args.baseline_cli] if args.baseline_cli else [])
    clis = [(cli, "features") for cli in builds] + ([(cli, ONE_CORE) for cli in builds] if pinned else []) + \
        ([(args.helper, "live"), (args.helper, "aubio")] if helped else [])
    print(f"  timing: {', '.join(' '.join(map(str, c)) for c in clis)} ({args.repeats} runs each of "
          f"{args.minutes:g} min and of 1 s)")
    engines = bench_engines(clis, long_wav, short_wav, out, args.repeats)
    engine = engines[0]
    baseline = engines[1] if args.baseline_cli else None
    one_core = engines[len(builds)] if pinned else None
    baseline_one_core = engines[len(builds) + 1] if pinned and args.baseline_cli else None
    live, aubio = (engines[-2], engines[-1]) if helped else (None, None)
    analysed = total - 1.0
    lib = None
    if not args.no_librosa:
        lib_seconds = min(args.librosa_seconds, total)
        print(f"  librosa pipeline on the first {lib_seconds:g} s, resampled to {args.librosa_sr} Hz")
        lib = bench_librosa(long_wav, lib_seconds, args.librosa_sr, 100)

    rows = []

    def row(name, wall, cpu, seconds, note=""):
        rows.append({"name": name, "wall": wall, "cpu": cpu, "audio_seconds": seconds,
                     "x_real_time": seconds / wall if wall > 0 else float("inf"),
                     "us_per_10ms": 1e6 * cpu / (seconds * 100), "core_share": cpu / seconds, "note": note})

    row("Cadenza engine, C++ (every feature)", engine["wall"], engine["cpu"], analysed,
        f"{args.minutes:g} min minus 1 s run")
    if baseline:
        row("  baseline build of the engine", baseline["wall"], baseline["cpu"], analysed, str(args.baseline_cli))
    if one_core:
        row("  the engine pinned to one core", one_core["wall"], one_core["cpu"], analysed, "both threads on it")
    if baseline_one_core:
        row("  the baseline build pinned to one core", baseline_one_core["wall"], baseline_one_core["cpu"], analysed,
            "both threads on it")
    if live:
        row("  the engine live (push, 512 frames a call)", live["wall"], live["cpu"], analysed, "one thread")
        row("aubio's own objects, one thread", aubio["wall"], aubio["cpu"], analysed, "the same analyses")
    thesis = None
    if lib:
        scale = total / lib["seconds"]
        steps = lib["steps"]
        for name, s in steps.items():
            row(f"  librosa {name}", s["wall"] * scale, s["cpu"] * scale, total,
                f"x{scale:.1f} from {lib['seconds']:.0f} s")
        base = [k for k in steps if k not in ("pyin", "yin")]
        for tracker in ("pyin", "yin"):
            keys = base + [tracker]
            row(f"thesis pipeline, librosa, with {tracker}", sum(steps[k]["wall"] for k in keys) * scale,
                sum(steps[k]["cpu"] for k in keys) * scale, total, f"x{scale:.1f} from {lib['seconds']:.0f} s")
        thesis = rows[-2]

    print()
    print(f"{'':44s} {'audio s':>8s} {'wall s':>9s} {'CPU s':>9s} {'x real time':>12s} {'us/10 ms':>10s} "
          f"{'core share':>10s}  note")
    for r in rows:
        print(f"{r['name']:44s} {r['audio_seconds']:8.0f} {r['wall']:9.3f} {r['cpu']:9.3f} {r['x_real_time']:12.1f} "
              f"{r['us_per_10ms']:10.1f} {100 * r['core_share']:9.3f}%  {r['note']}")
    e = rows[0]
    print()
    print(f"C++ engine: {e['us_per_10ms']:.1f} us of CPU per 10 ms frame offline, {e['x_real_time']:.0f}x real time "
          f"by wall clock ({analysed / e['cpu']:.0f}x by CPU time)")
    if live:
        print(f"live, a {args.sr} Hz stream takes {100 * live['cpu'] / analysed:.3f}% of one core "
              f"({1e6 * live['cpu'] / (analysed * 100):.1f} us per 10 ms frame; target < 1%)")
    # The same measure for each: CPU seconds one core spends on the whole length of audio.
    per_core = [("the engine", engine)] + ([("the baseline build", baseline)] if baseline else []) + \
        ([("the engine on one core", one_core)] if one_core else []) + \
        ([("the baseline build on one core", baseline_one_core)] if baseline_one_core else []) + \
        ([("the engine live", live), ("aubio's own objects", aubio)] if live else [])
    print(f"CPU seconds for {args.minutes:g} min of {args.sr} Hz audio, one core: " +
          ", ".join(f"{name} {run['cpu'] * total / analysed:.3f} s" for name, run in per_core))
    if thesis:
        print(f"the thesis pipeline (pyin) takes {thesis['wall']:.0f} s for {total:.0f} s of audio "
              f"({thesis['x_real_time']:.2f}x real time); the engine is {thesis['wall'] / e['wall']:.0f}x faster")
    for run in engines:
        walls = [w for w, _ in run["runs"]["long"]]
        cpus = [c for _, c in run["runs"]["long"]]
        print(f"runs of {run['cli']}: {args.minutes:g} min {min(walls):.3f}-{max(walls):.3f} s wall, "
              f"{min(cpus):.3f}-{max(cpus):.3f} s CPU; 1 s best {run['short_wall']:.3f} s wall")
    print("CLI time includes decoding the WAV and writing the .npy; offline, the CLI analyses on two threads")
    versions = f"numpy {np.__version__}"
    if lib:
        import librosa

        versions += f", librosa {librosa.__version__}"
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; Python "
          f"{platform.python_version()}, {versions}")
    report = {"cli": str(args.cli), "minutes": args.minutes, "sr": args.sr, "librosa": lib, "engine": engine,
              "baseline": baseline, "one_core": one_core, "baseline_one_core": baseline_one_core, "live": live, "aubio": aubio, "rows": rows, "cpus": os.cpu_count(), "versions": versions}
    (out / "benchmark.json").write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {out / 'benchmark.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
