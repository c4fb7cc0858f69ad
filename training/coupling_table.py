"""The coupling table: every piece of the evaluation set on every path the music reaches the node
by, the node's motion as shipped and the procedural gestures alone, measured by training.coupling.

    python3 -m training.coupling_table [--out TABLE.md] [--work DIR] [--only NAME ...]
                                       [--paths audio audio-25dB file live] [--profile NAME]

The set is the demo's Träumerei (its committed MIDI file) and the generated performances of
training.performances. On the audio path each is rendered by the build machine's renderer
(`build/tools/cadenza-render`, FluidSynth with the FluidR3 soundfont) and the node bakes the audio;
on the audio-25dB path the same render 25 dB quieter (a quiet bus, a microphone at modest gain:
the motion should not depend on the level); on the file path the node bakes the MIDI file; on the live path the file is played to the node
through InputEventMIDI at its own times (tools/node_motion.gd, training.coupling's --path). Each with
the shipped model and without it, measured against the notes of the MIDI file. Work files go to
--work (default build/coupling). Prints the markdown table and writes it to --out when given. A row
whose figures miss the targets (z >= 3, both correlations >= 0.3, no frozen window) is marked;
r(speed, velocity) is judged only where the velocity varies (velocity sd >= 10 of 127, see
training.coupling).
**learned adds** is the mean distance of the 14 joints from the procedural gestures' alone (what
the learned model changes). Each row also gives the music's own r(density, velocity): where it is high, a motion that follows
only one of note rate and loudness meets both correlations.
A second table gives the procedural gestures' size on each piece from audio and from MIDI
(`cadenza-cli gestures --no-model`, the same engine at 100 frames/s; MIDI with --beats-from-onsets, as the node
takes it): the 5-95 % range in degrees of the head's nod (Head and Neck pitch), the torso's pitch
and tilt (Spine, Chest and UpperChest summed) and the left shoulder's raise.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from .coupling import VELOCITY_VARIES_SD, coupling, midi_onsets, node_motion
from .engine_features import REPO, _run, default_cli, render_midi
from .performances import PIECES, write_midi
from .wav import read_wav, write_wav

TRAUMEREI = REPO / "godot_project" / "demo" / "music" / "traumerei.mid"
PROCEDURAL = "procedural alone"
MOTIONS = (("node as shipped", None), (PROCEDURAL, "none"))
# The audio a second time, this much quieter: a quiet bus, a microphone at modest gain.
QUIET_DB = -25.0
QUIET_AUDIO = f"audio{QUIET_DB:+.0f}dB"
TABLE_PATHS = ("audio", QUIET_AUDIO, "file", "live")


def meets(result):
    velocity_met = result["r_speed_velocity"] >= 0.3 or result["velocity_sd"] < VELOCITY_VARIES_SD
    return result["z"] >= 3.0 and result["r_speed_density"] >= 0.3 and velocity_met and result["frozen_share"] == 0.0


def quieter(wav: Path, out: Path, db: float = QUIET_DB) -> Path:
    samples, rate = read_wav(wav)
    write_wav(out, samples * 10.0 ** (db / 20.0), rate)
    return out


def piece_midi(name: str, work: Path) -> Path:
    if name == "traumerei":
        return TRAUMEREI
    path = work / f"{name}.mid"
    write_midi(PIECES[name](), path)
    return path


def amplitudes(music: Path, profile: str, cli: Path, out: Path):
    """5-95 % ranges in degrees of the procedural gestures' head nod, torso pitch and tilt, shoulder
    raise, for audio or (beats from the notes) a MIDI file."""
    midi = ["--beats-from-onsets"] if music.suffix == ".mid" else []
    _run([cli, "gestures", music, "--out", out, "--profile", profile, "--no-model", "--quiet", *midi], f"the gestures of {music.name}")
    with open(out, newline="") as file:
        rows = list(csv.reader(file))
    column = {name: i for i, name in enumerate(rows[0])}
    values = np.array(rows[1:], dtype=float)

    def spread(*names):
        total = sum(values[:, column[name]] for name in names)
        return float(np.percentile(total, 95) - np.percentile(total, 5))

    return {"head": spread("Head_x", "Neck_x"), "torso_pitch": spread("Spine_x", "Chest_x", "UpperChest_x"),
            "torso_tilt": spread("Spine_z", "Chest_z", "UpperChest_z"), "shoulder": spread("LeftShoulder_z")}


def rows(names, work: Path, profile: str, paths=TABLE_PATHS):
    """(piece, path, motion, figures) for every piece, path and motion; the figures of the first row
    of a piece and source (audio, MIDI) also hold the gestures' amplitudes."""
    cli = default_cli()
    for name in names:
        midi = piece_midi(name, work)
        onsets = midi_onsets(midi, cli)
        sizes = {}
        for path in paths:
            music = midi
            if path in ("audio", QUIET_AUDIO):
                music = work / f"{name}.wav"
                render_midi(midi, music)
            if path == QUIET_AUDIO:
                music = quieter(music, work / f"{name}.quiet.wav")
            source = "MIDI" if music.suffix == ".mid" else "audio"
            motions = {label: node_motion(music, 30, profile, model, "audio" if source == "audio" else path)
                       for label, model in MOTIONS}
            for label, positions in motions.items():
                result = coupling(positions, 30, *onsets)
                result["seconds"] = len(positions) / 30
                result["learned_mm"] = 1000.0 * float(np.linalg.norm(
                    positions - motions[PROCEDURAL], axis=-1).mean())
                if source not in sizes:
                    sizes[source] = result["size"] = amplitudes(music, profile, cli, work / f"{name}.{path}.gestures.csv")
                yield name, path, label, result


def table(results):
    lines = ["| piece | path | motion | length | events | BA | random | z | r(speed, density) | r(speed, velocity) "
             "| r(density, velocity) | velocity sd | frozen | mean speed | jerk | learned adds | targets |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, path, label, r in results:
        lines.append(
            f"| {name} | {path} | {label} | {r['seconds']:.0f} s | {r['events']} | {r['ba']:.3f} "
            f"| {r['random_mean']:.3f} ± {r['random_sd']:.3f} | {r['z']:+.1f} | {r['r_speed_density']:+.2f} "
            f"| {r['r_speed_velocity']:+.2f} | {r['r_density_velocity']:+.2f} | {r['velocity_sd']:.0f} "
            f"| {r['frozen_share']:.0%} "
            f"| {r['mean_speed'] * 1000:.1f} mm/s "
            f"| {r['jerk']:.1f} m/s³ | {r['learned_mm']:.1f} mm | {'met' if meets(r) else '**missed**'} |")
    lines += ["", "| piece | from | head nod | torso pitch | torso tilt | shoulder raise |", "|---|---|---|---|---|---|"]
    for name, path, _, r in results:
        if "size" in r:
            size = r["size"]
            lines.append(f"| {name} | {'audio' if path == 'audio' else 'MIDI'} | {size['head']:.1f}° "
                         f"| {size['torso_pitch']:.1f}° | {size['torso_tilt']:.1f}° | {size['shoulder']:.1f}° |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    names = ["traumerei", *PIECES]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="also write the table here")
    parser.add_argument("--work", type=Path, default=REPO / "build" / "coupling", help="work files")
    parser.add_argument("--only", nargs="*", choices=names, help="these pieces (default: all)")
    parser.add_argument("--paths", nargs="*", choices=TABLE_PATHS, help="these paths (default: all)")
    parser.add_argument("--profile", default="normal", help="the node's preset (default normal)")
    args = parser.parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    results = []
    try:
        for row in rows(args.only or names, args.work, args.profile, args.paths or TABLE_PATHS):
            results.append(row)
            name, path, label, r = row
            print(f"{name:10} {path:12} {label:17} z {r['z']:+5.1f} r {r['r_speed_density']:+.2f} "
                  f"{r['r_speed_velocity']:+.2f} frozen {r['frozen_share']:.0%} jerk {r['jerk']:.1f}", file=sys.stderr)
    except (OSError, ValueError, RuntimeError) as error:
        print(f"coupling_table: {error}", file=sys.stderr)
        return 2
    text = table(results)
    print(text, end="")
    if args.out:
        args.out.write_text(text)
    return 0 if all(meets(r) for *_, r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
