#!/usr/bin/env python3
"""The soak: headless Godot with characters on every kind of source at once (a stream player, a
live bus, live MIDI) and a random change every few seconds (tools/soak.gd), watched from outside.

    tools/cadenza soak [--minutes N] [--seed S] [--period SECONDS]

Samples the Godot process's resident memory, threads and open files from /proc every second,
counts its error lines (the corrupt model's message, which the soak causes on purpose, apart from
everything else) and prints a summary. Exits 1 on a crash or timeout, an unexpected error or
warning line (or no error for the corrupt model the soak gives), memory growth after the warm-up
above GROWTH_MB_PER_HOUR for the time measured plus NOISE_MB (not judged under a sanitizer, whose
allocator keeps freed memory aside), threads or open files not back to their baseline once
everything is as it started, or a kind of source that signalled no beats once settled at the end.
"""

import argparse
import os
import queue
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import stuck_process
from godot_tests import output_lines

REPO = Path(__file__).resolve().parent.parent
MARK = "@@soak "
GROWTH_MB_PER_HOUR = 1.0
# How far resident memory wanders without leaking (the allocator keeping and returning pages as
# streams are analysed and characters made): the first quarter-hour of a soak on this machine.
NOISE_MB = 4.0
WARMUP_FRACTION, WARMUP_MIN_SECONDS = 0.2, 20.0
ERROR_LINE = re.compile(r"^(ERROR|SCRIPT ERROR|USER ERROR|WARNING|USER WARNING|SCRIPT WARNING): ")
SANITIZER_LINE = re.compile(r"^(==\d+==)?(WARNING|ERROR): \w+Sanitizer: ")
# What the soak provokes on purpose: the corrupt model, reported once per character given it.
EXPECTED = [re.compile(r"MusicGestureModifier3D: the model is not used, procedural gestures carry on: "
                       r"'user://soak_corrupt_model_\d+\.onnx'")]


def sample(pid):
    """(seconds since start, resident MB, threads, open files) of `pid` now, or None if it is gone."""
    try:
        with open(f"/proc/{pid}/status") as status:
            rss_kb = next(int(line.split()[1]) for line in status if line.startswith("VmRSS:"))
        return (time.monotonic(), rss_kb / 1024.0, len(os.listdir(f"/proc/{pid}/task")),
                len(os.listdir(f"/proc/{pid}/fd")))
    except (OSError, StopIteration):
        return None


def settled_counts(pid, times=5, interval=0.4):
    """Threads and open files, the fewest of a few samples: a thread that is just ending, a file
    just being read, do not count."""
    taken = []
    for _ in range(times):
        if (now := sample(pid)) is not None:
            taken.append(now)
        time.sleep(interval)
    return {"threads": min(s[2] for s in taken), "files": min(s[3] for s in taken)} if taken else {}


def growth(samples, warmup_end):
    """Resident memory's growth after the warm-up: (MB per hour by least squares, hours measured)."""
    points = [(t, rss) for t, rss, _, _ in samples if t >= warmup_end]
    if len(points) < 3:
        return 0.0, 0.0
    n = len(points)
    mean_t = sum(t for t, _ in points) / n
    mean_rss = sum(rss for _, rss in points) / n
    variance = sum((t - mean_t) ** 2 for t, _ in points)
    slope = sum((t - mean_t) * (rss - mean_rss) for t, rss in points) / variance if variance else 0.0
    return slope * 3600.0, (points[-1][0] - points[0][0]) / 3600.0


def counts(text):
    """'a=1 b=2' -> {'a': 1, 'b': 2}."""
    return {key: int(value) for key, value in (part.split("=") for part in text.split())}


def verdict(result):
    """The reasons the soak failed (empty: it passed), from what was observed."""
    problems = []
    if result["exit"] != 0:
        problems.append(result["exit_text"])
    if result["unexpected"]:
        problems.append(f"{len(result['unexpected'])} unexpected error line(s)")
    limit = GROWTH_MB_PER_HOUR * result["hours"] + NOISE_MB
    if not result.get("sanitized") and result["growth_mb"] > limit:
        problems.append(f"resident memory grew {result['growth_mb']:.1f} MB after the warm-up (limit {limit:.1f} MB)")
    for what in ("threads", "files"):
        baseline, end = result["baseline"].get(what), result["end"].get(what)
        if baseline is None or end is None:
            problems.append(f"no {what} count at the baseline and the end")
        elif end != baseline:
            problems.append(f"{what}: {end} at the end, {baseline} at the baseline")
    if result["changes"].get("model", 0) and not result["expected"]:
        problems.append("the corrupt model was given, and no error said so")
    settled = result["beats_after_restore"]
    if not settled or min(settled.values()) == 0:
        problems.append(f"a kind of source signalled no beats once settled at the end: {settled}")
    return problems


def soak(args):
    seconds = args.minutes * 60.0
    command = [args.godot, "--headless", "--path", str(REPO / "godot_project"), "-s", "../tools/soak.gd", "--",
               "--seconds", f"{seconds:g}", "--seed", str(args.seed), "--period", f"{args.period:g}"]
    print("soak: " + " ".join(command), flush=True)
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                               text=True, errors="replace", start_new_session=True)
    lines = output_lines(process)
    start = time.monotonic()
    deadline = start + seconds + args.slack
    samples, marks = [], {}
    result = {"expected": [], "unexpected": [], "changes": {}, "beats": {}, "beats_after_restore": {},
              "baseline": {}, "end": {}}
    next_sample = start
    in_report = False
    while True:
        now = time.monotonic()
        if now >= next_sample:
            if (taken := sample(process.pid)) is not None:
                samples.append(taken)
            next_sample = now + 1.0
        if now > deadline:
            print(f"soak: FAIL: Godot still running {args.slack:g} s past the soak's end; "
                  + "\n    ".join(stuck_process.describe(process.pid)), flush=True)
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            result.update(exit=1, exit_text="timed out")
            break
        try:
            line = lines.get(timeout=max(0.0, min(next_sample, deadline) - time.monotonic()))
        except queue.Empty:
            continue
        if line is None:
            code = process.wait()
            result.update(exit=code, exit_text=f"Godot exited with {code}" if code >= 0 else
                          f"Godot crashed ({signal.Signals(-code).name})")
            break
        if line.startswith(MARK):
            what, _, rest = line[len(MARK):].partition(" ")
            if args.verbose or what != "change":
                print(line, flush=True)
            if what in ("baseline", "restored"):
                result["baseline" if what == "baseline" else "end"] = settled_counts(process.pid)
                marks[what] = time.monotonic()
            elif what in ("beats", "beats_after_restore", "changes"):
                result[what] = counts(rest)
        elif in_report:  # a sanitizer's report is shown whole
            print(f"    {line}", flush=True)
            in_report = not line.startswith("SUMMARY: ")
        elif ERROR_LINE.match(line) or SANITIZER_LINE.match(line):
            in_report = bool(SANITIZER_LINE.match(line))
            kind = "expected" if any(p.search(line) for p in EXPECTED) else "unexpected"
            result[kind].append(line)
            if kind == "unexpected":
                print(f"soak: unexpected: {line}", flush=True)

    run_start = marks.get("baseline", start)
    run_end = marks.get("restored", samples[-1][0] if samples else start)
    warmup_end = run_start + max(WARMUP_MIN_SECONDS, WARMUP_FRACTION * (run_end - run_start))
    measured = [s for s in samples if s[0] <= run_end]
    rate, hours = growth(measured, warmup_end)
    # A sanitizer's allocator keeps freed memory aside (ASan's quarantine), so memory is not judged then.
    result.update(growth_mb=rate * hours, hours=hours,
                  sanitized=any(runtime in os.environ.get("LD_PRELOAD", "") for runtime in ("libasan", "libtsan")))
    rss = [s[1] for s in measured if s[0] >= warmup_end]
    print(f"soak: {seconds / 60:g} min, seed {args.seed}, a change every {args.period:g} s: "
          f"{sum(result['changes'].values())} changes ({', '.join(f'{k} {v}' for k, v in result['changes'].items())})")
    print(f"soak: beats over the run {result['beats']}, once settled at the end {result['beats_after_restore']}")
    if rss:
        print(f"soak: resident memory after the warm-up ({warmup_end - run_start:.0f} s): {rss[0]:.1f} MB, then "
              f"{min(rss):.1f}-{max(rss):.1f} MB, {rss[-1]:.1f} MB at the end; growth {rate:+.2f} MB/h over "
              f"{hours * 60:.1f} min ({rate * hours:+.2f} MB; limit {GROWTH_MB_PER_HOUR:g} MB/h + {NOISE_MB:g} MB"
              + ("; not judged under a sanitizer)" if result["sanitized"] else ")"))
    print(f"soak: threads {result['baseline'].get('threads')} at the baseline, {result['end'].get('threads')} at "
          f"the end; open files {result['baseline'].get('files')}, {result['end'].get('files')}")
    print(f"soak: error lines: {len(result['expected'])} expected (the corrupt model), "
          f"{len(result['unexpected'])} unexpected")
    problems = verdict(result)
    print("soak: PASS" if not problems else "soak: FAIL: " + "; ".join(problems), flush=True)
    return 0 if not problems else 1


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=1.0, help="how long the changes go on (default 1)")
    parser.add_argument("--seed", type=int, default=1, help="the changes' random seed (default 1)")
    parser.add_argument("--period", type=float, default=3.0, help="seconds between changes (default 3)")
    parser.add_argument("--godot", default=os.environ.get("GODOT") or "godot", help="Godot binary ($GODOT or godot)")
    parser.add_argument("--slack", type=float, default=180.0,
                        help="seconds Godot may take past the changes to set up, settle and quit (default 180)")
    parser.add_argument("--verbose", action="store_true", help="print every change as it is made")
    return soak(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
