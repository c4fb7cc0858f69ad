"""The coupling table: every piece of the evaluation set, the node's motion as shipped and the
procedural gestures alone, on the audio path, measured by training.coupling.

    python3 -m training.coupling_table [--out TABLE.md] [--work DIR] [--only NAME ...] [--profile NAME]

The set is the demo's Träumerei (its committed MIDI file) and the generated performances of
training.performances; each is rendered to audio by the build machine's renderer (`build/tools/cadenza-render`,
FluidSynth with the FluidR3 soundfont), baked by the node (tools/node_motion.gd) with the shipped
model and without it, and measured against the notes of its MIDI file. Work files go to --work
(default build/coupling). Prints the markdown table and writes it to --out when given. A row whose
figures miss issue 13's targets (z >= 3, both correlations >= 0.3, no frozen window) is marked.
A second table gives the procedural gestures' size on each piece (`cadenza-cli gestures`, the same
engine at 100 frames/s): the 5-95 % range in degrees of the head's nod (Head and Neck pitch), the
torso's pitch and tilt (Spine, Chest and UpperChest summed) and the left shoulder's raise.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from .coupling import coupling, midi_onsets, node_motion
from .engine_features import REPO, _run, default_cli, render_midi
from .performances import PIECES, write_midi

TRAUMEREI = REPO / "godot_project" / "demo" / "music" / "traumerei.mid"
MOTIONS = (("node as shipped", None), ("procedural alone", "none"))


def meets(result):
    return (result["z"] >= 3.0 and result["r_speed_density"] >= 0.3 and result["r_speed_velocity"] >= 0.3
            and result["frozen_share"] == 0.0)


def piece_midi(name: str, work: Path) -> Path:
    if name == "traumerei":
        return TRAUMEREI
    path = work / f"{name}.mid"
    write_midi(PIECES[name](), path)
    return path


def amplitudes(audio: Path, profile: str, cli: Path):
    """5-95 % ranges in degrees of the procedural gestures' head nod, torso pitch and tilt, shoulder raise."""
    out = audio.with_suffix(".gestures.csv")
    _run([cli, "gestures", audio, "--out", out, "--profile", profile, "--quiet"], f"the gestures of {audio.name}")
    with open(out, newline="") as file:
        rows = list(csv.reader(file))
    column = {name: i for i, name in enumerate(rows[0])}
    values = np.array(rows[1:], dtype=float)

    def spread(*names):
        total = sum(values[:, column[name]] for name in names)
        return float(np.percentile(total, 95) - np.percentile(total, 5))

    return {"head": spread("Head_x", "Neck_x"), "torso_pitch": spread("Spine_x", "Chest_x", "UpperChest_x"),
            "torso_tilt": spread("Spine_z", "Chest_z", "UpperChest_z"), "shoulder": spread("LeftShoulder_z")}


def rows(names, work: Path, profile: str):
    cli = default_cli()
    for name in names:
        midi = piece_midi(name, work)
        audio = work / f"{name}.wav"
        render_midi(midi, audio)
        onsets = midi_onsets(midi, cli)
        size = amplitudes(audio, profile, cli)
        for label, model in MOTIONS:
            positions = node_motion(audio, 30, profile, model)
            result = coupling(positions, 30, *onsets)
            result["seconds"] = len(positions) / 30
            result.update(size)
            yield name, label, result


def table(results):
    lines = ["| piece | motion | length | events | BA | random | z | r(speed, density) | r(speed, velocity) "
             "| frozen | mean speed | jerk | targets |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, label, r in results:
        lines.append(
            f"| {name} | {label} | {r['seconds']:.0f} s | {r['events']} | {r['ba']:.3f} "
            f"| {r['random_mean']:.3f} ± {r['random_sd']:.3f} | {r['z']:+.1f} | {r['r_speed_density']:+.2f} "
            f"| {r['r_speed_velocity']:+.2f} | {r['frozen_share']:.0%} | {r['mean_speed'] * 1000:.1f} mm/s "
            f"| {r['jerk']:.1f} m/s³ | {'met' if meets(r) else '**missed**'} |")
    lines += ["", "| piece | head nod | torso pitch | torso tilt | shoulder raise |", "|---|---|---|---|---|"]
    for name, label, r in results:
        if label == MOTIONS[0][0]:
            lines.append(f"| {name} | {r['head']:.1f}° | {r['torso_pitch']:.1f}° | {r['torso_tilt']:.1f}° "
                         f"| {r['shoulder']:.1f}° |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    names = ["traumerei", *PIECES]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="also write the table here")
    parser.add_argument("--work", type=Path, default=REPO / "build" / "coupling", help="work files")
    parser.add_argument("--only", nargs="*", choices=names, help="these pieces (default: all)")
    parser.add_argument("--profile", default="normal", help="the node's preset (default normal)")
    args = parser.parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    results = []
    try:
        for row in rows(args.only or names, args.work, args.profile):
            results.append(row)
            print(f"{row[0]:10} {row[1]:17} z {row[2]['z']:+5.1f} r {row[2]['r_speed_density']:+.2f} "
                  f"{row[2]['r_speed_velocity']:+.2f} frozen {row[2]['frozen_share']:.0%}", file=sys.stderr)
    except (OSError, ValueError, RuntimeError) as error:
        print(f"coupling_table: {error}", file=sys.stderr)
        return 2
    text = table(results)
    print(text, end="")
    if args.out:
        args.out.write_text(text)
    return 0 if all(meets(r) for _, _, r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
