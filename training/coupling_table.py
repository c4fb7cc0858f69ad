"""The coupling table: every piece of the evaluation set, the node's motion as shipped and the
procedural gestures alone, on the audio path, measured by training.coupling.

    python3 -m training.coupling_table [--out TABLE.md] [--work DIR] [--only NAME ...] [--profile NAME]

The set is the demo's Träumerei (its committed MIDI file) and the generated performances of
training.performances; each is rendered to audio by the project's renderer (`cadenza-cli render`,
FluidSynth with the FluidR3 soundfont), baked by the node (tools/node_motion.gd) with the shipped
model and without it, and measured against the notes of its MIDI file. Work files go to --work
(default build/coupling). Prints the markdown table and writes it to --out when given. A row whose
figures miss issue 13's targets (z >= 3, both correlations >= 0.3, no frozen window) is marked.
"""

import argparse
import sys
from pathlib import Path

from .coupling import coupling, midi_onsets, node_motion
from .engine_features import REPO, _run, default_cli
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


def rows(names, work: Path, profile: str):
    cli = default_cli()
    for name in names:
        midi = piece_midi(name, work)
        audio = work / f"{name}.wav"
        _run([cli, "render", midi, "--out", audio], f"rendering {name}")
        onsets = midi_onsets(midi, cli)
        for label, model in MOTIONS:
            positions = node_motion(audio, 30, profile, model)
            result = coupling(positions, 30, *onsets)
            result["seconds"] = len(positions) / 30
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
