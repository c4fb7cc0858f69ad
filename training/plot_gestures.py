#!/usr/bin/env python3
"""Plots the procedural gestures against the music's beats and loudness, for the docs.

    tools/cadenza build
    tools/cadenza exec python3 training/plot_gestures.py IN [--profile normal] [--start 20] [--seconds 12]
                                                            [--out docs/images/gestures.png]

IN is any audio or MIDI file. The gestures come from `cadenza-cli gestures --no-model` (the C++
engines the Godot node runs, without the learned model); this script only draws them: joint angles over time with the detected beats as
vertical lines, and RMS beneath.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from training.atomic import replacing  # noqa: E402
from training.engine_features import default_cli  # noqa: E402

SHOWN = [("Head_x", "head nod (pitch forward)"), ("Spine_z", "spine sway (tilt right)"),
         ("LeftShoulder_z", "left shoulder raise"), ("Chest_x", "chest pitch (breathing, lift, phrase posture)")]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", type=Path)
    parser.add_argument("--profile", default="normal")
    parser.add_argument("--start", type=float, default=0.0, help="seconds into the piece")
    parser.add_argument("--seconds", type=float, default=12.0, help="how long a stretch to plot")
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images" / "gestures.png")
    args = parser.parse_args()
    try:
        cli = default_cli()
    except FileNotFoundError as missing:
        sys.exit(str(missing))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with tempfile.TemporaryDirectory() as scratch:
        table = Path(scratch) / "gestures.csv"
        subprocess.run([str(cli), "gestures", str(args.input), "--out", str(table), "--profile", args.profile,
                        "--no-model", "--quiet"], check=True)
        with open(table) as f:
            rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=np.float64)
    column = {name: i for i, name in enumerate(header)}
    t = data[:, column["time"]]
    keep = (t >= args.start) & (t < args.start + args.seconds)
    t, data = t[keep], data[keep]
    beats = t[data[:, column["beat"]] > 0]

    figure, axes = plt.subplots(len(SHOWN) + 1, 1, figsize=(10, 8), sharex=True)
    for axis, (name, label) in zip(axes, SHOWN):
        axis.plot(t, data[:, column[name]], lw=1.2)
        axis.set_ylabel("degrees")
        axis.set_title(label, fontsize=9, loc="left")
        for b in beats:
            axis.axvline(b, color="0.8", lw=0.6, zorder=0)
    axes[-1].plot(t, data[:, column["rms"]], color="tab:orange", lw=1.0)
    axes[-1].set_ylabel("RMS")
    axes[-1].set_xlabel("seconds (grey lines: detected beats)")
    figure.suptitle(f"Procedural gestures ({args.profile}) on {args.input.name}", fontsize=11)
    figure.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with replacing(args.out) as temporary:
        figure.savefig(temporary, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
