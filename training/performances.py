"""Expressive piano performances made as MIDI files, for judging how the motion follows the music.

    python3 -m training.performances OUT_DIR [--only NAME ...]

Each piece is a score (notes on a grid of beats) played the way a pianist plays it: a tempo curve
(a slow arch over each phrase, a ritardando into its end, a fermata or an accelerando where the
piece says), dynamics (crescendo and diminuendo across phrases, accents on strong beats and on
marked notes, a melody voiced above its accompaniment), chords spread by a few milliseconds, timing
and velocity jitter of a human hand, and the sustain pedal (CC 64) changed with the harmony. All of
it comes from a seeded generator, so a name always gives the same file, byte for byte.

The set spans what the motion must follow: slow and fast, legato and staccato, steady and free:
- chorale: 4-part chords at 52 BPM, long crescendi, a fermata at each phrase end;
- nocturne: a cantabile melody over broken-chord triplets at 60 BPM, strong rubato;
- waltz: 3/4 at 168 BPM (a bar a second), accented downbeats, an accelerando and a rallentando;
- etude: running sixteenths at 132 BPM, accents every beat, terraced dynamics;
- march: at 112 BPM, a strain of dotted rhythms and staccato chords, a trio of oom-pah quarters
  and a break strain of running eighths, sforzandi;
- ballad: a syncopated melody at 84 BPM, off-beat accents and pauses between phrases.
Träumerei, the demo's own recording-like MIDI file, completes the evaluation set
(training.coupling_table).
"""

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path

import mido
import numpy as np

TICKS_PER_BEAT = 480
FILE_TEMPO = 500_000  # µs per MIDI beat in the file: 120 BPM, so a tick is 1/960 s and times are exact


@dataclass
class Note:
    beat: float  # onset, in the score's beats
    beats: float  # length
    pitch: int
    velocity: float  # 0..1 before dynamics: the voice's weight
    accent: float = 0.0  # extra loudness, 0..1


@dataclass
class Piece:
    name: str
    notes: list
    tempo: callable  # BPM at a score beat
    dynamics: callable  # 0..1 at a score beat: the phrase's loudness
    beats_per_bar: int
    pedal_every: float = 0.0  # beats between pedal changes; 0: no pedal
    pauses: dict = field(default_factory=dict)  # score beat -> seconds of silence added before it


def phrase_arch(beat, length, low, high):
    """0..1 curve rising from `low` to `high` over the first 2/3 of each phrase and back."""
    u = (beat % length) / length
    rise = np.sin(np.pi * min(u / 0.66, 1.0) / 2) if u < 0.66 else np.cos(np.pi * (u - 0.66) / 0.68)
    return low + (high - low) * rise


def rubato(beat, length, bpm, depth, ritardando):
    """Tempo that pushes into the middle of each phrase and slows into its end."""
    u = (beat % length) / length
    return bpm * (1.0 + depth * np.sin(np.pi * u) - ritardando * max(0.0, (u - 0.8) / 0.2) ** 2)


def chords(progression, start, beats_each, voicing, velocity, accent_first=0.0):
    notes = []
    for i, root in enumerate(progression):
        for k, interval in enumerate(voicing):
            notes.append(Note(start + i * beats_each, beats_each * 0.95, root + interval,
                              velocity + (0.12 if k == len(voicing) - 1 else 0.0), accent_first))
    return notes


def chorale():
    progression = [48, 53, 55, 48, 45, 50, 55, 48, 52, 53, 50, 55, 48, 41, 43, 48] * 3
    notes = chords(progression, 0.0, 1.0, (0, 7, 16, 24), 0.5)
    return Piece("chorale", notes, lambda b: rubato(b, 16, 52, 0.06, 0.45), lambda b: phrase_arch(b, 16, 0.35, 0.95),
                 4, pedal_every=2.0, pauses={16.0: 1.2, 32.0: 1.2})


def nocturne():
    melody = [76, 74, 72, 74, 76, 79, 77, 76, 74, 72, 71, 72, 74, 76, 72, 69]
    bass = [48, 53, 55, 48]
    notes = []
    for phrase in range(3):
        base = phrase * 16.0
        for i, pitch in enumerate(melody):
            notes.append(Note(base + i, 0.95, pitch + (2 if phrase == 1 else 0), 0.75, 0.3 if i % 4 == 0 else 0.0))
        for bar in range(4):
            root = bass[bar] + (2 if phrase == 1 else 0)
            for beat in range(4):
                for t, interval in enumerate((0, 7, 12)):
                    notes.append(Note(base + bar * 4 + beat + t / 3, 0.3, root + interval, 0.35))
    return Piece("nocturne", notes, lambda b: rubato(b, 8, 60, 0.15, 0.5), lambda b: phrase_arch(b, 16, 0.3, 0.9), 4,
                 pedal_every=4.0)


def waltz():
    notes = []
    progression = [43, 48, 50, 43, 45, 50, 55, 48] * 6
    tune = [71, 72, 74, 76, 74, 72, 71, 69]
    for bar, root in enumerate(progression):
        b = bar * 3.0
        notes.append(Note(b, 0.9, root, 0.6, 0.6))
        for k in (1, 2):
            for interval in (12, 16, 19):
                notes.append(Note(b + k, 0.4, root + interval, 0.4))
        notes.append(Note(b, 2.0, tune[bar % len(tune)] + (12 if 16 <= bar < 32 else 0), 0.8, 0.3))
    # An accelerando through the second half and a rallentando into the last bars.
    tempo = lambda b: 168 * (1.0 + 0.12 * min(1.0, max(0.0, (b - 72) / 48)) - 0.35 * max(0.0, (b - 132) / 12) ** 2)
    return Piece("waltz", notes, tempo, lambda b: phrase_arch(b, 24, 0.4, 1.0), 3, pedal_every=3.0)


def etude():
    notes = []
    pattern = [0, 4, 7, 12, 16, 12, 7, 4]
    roots = [60, 65, 67, 60, 57, 62, 67, 60] * 3
    for bar, root in enumerate(roots):
        for k in range(16):
            beat = bar * 4 + k / 4
            notes.append(Note(beat, 0.22, root + pattern[k % 8], 0.55, 0.5 if k % 4 == 0 else 0.0))
        notes.append(Note(bar * 4, 3.8, root - 24, 0.6, 0.3))
    # Terraced dynamics: piano, forte, mezzo-forte phrases, each with a crescendo.
    terrace = lambda b: [0.35, 0.9, 0.6][int(b // 32) % 3] + 0.1 * (b % 32) / 32
    return Piece("etude", notes, lambda b: rubato(b, 32, 132, 0.04, 0.3), terrace, 4)


def march():
    """A march in its form: the march strain's dotted rhythm, a trio of oom-pah quarters under a
    held tune, and a break strain of running eighths, eight bars each: the trio piano and the break
    strain forte, as marches mark them, each strain with its own crescendo and diminuendo."""
    notes = []
    roots = [48, 53, 55, 48, 48, 57, 55, 48] * 3
    trio_tune = [72, 74, 76, 74, 72, 71, 72, 72]
    run = [0, 4, 7, 4, 12, 7, 4, 7]
    for bar, root in enumerate(roots):
        b = bar * 4.0
        strain = bar // 8
        if strain == 0:
            for beat, length in ((0, 0.75), (0.75, 0.25), (1, 0.5), (2, 0.75), (2.75, 0.25), (3, 0.5)):
                strong = beat in (0, 2)
                for interval in (12, 16, 19):
                    notes.append(Note(b + beat, length * 0.5, root + interval, 0.55, 0.5 if strong else 0.0))
                if strong:
                    notes.append(Note(b + beat, 0.9, root, 0.6, 0.4))
        elif strain == 1:
            for beat in range(4):
                if beat % 2 == 0:
                    notes.append(Note(b + beat, 0.9, root - (7 if beat == 2 else 0), 0.6, 0.3))
                else:
                    notes.extend(chords([root + 12], b + beat, 0.45, (4, 7), 0.4))
            notes.append(Note(b, 1.9, trio_tune[bar % 8], 0.8, 0.2))
            notes.append(Note(b + 2, 1.9, trio_tune[bar % 8] + 2, 0.75))
        else:
            for k in range(7 if bar % 4 == 3 else 8):  # the phrase's sforzando takes the last eighth
                notes.append(Note(b + k / 2, 0.4, root + 12 + run[k], 0.6, 0.4 if k % 4 == 0 else 0.0))
            for beat in (0, 2):
                notes.append(Note(b + beat, 0.9, root, 0.6, 0.4))
        if bar % 4 == 3:  # a sforzando chord closing each phrase
            notes.extend(chords([root + 12], b + 3.5, 0.5, (0, 4, 7, 12), 0.8, 1.0))
    strains = lambda b: [0.9, 0.55, 1.0][min(2, int(b // 32))] * phrase_arch(b, 32, 0.45, 1.0)
    return Piece("march", notes, lambda b: rubato(b, 16, 112, 0.03, 0.25), strains, 4)


def ballad():
    notes = []
    roots = [45, 50, 43, 48] * 4
    tune = [(0.0, 1.5, 76), (1.5, 1.0, 74), (2.5, 1.5, 72), (4.0, 0.5, 71), (4.5, 1.0, 72), (5.5, 2.5, 69)]
    for bar, root in enumerate(roots):
        b = bar * 4.0
        for beat in (0, 1.5, 3):  # a 3+3+2 bass pattern
            notes.append(Note(b + beat, 1.2, root, 0.5, 0.3 if beat == 0 else 0.0))
            notes.append(Note(b + beat + 0.5, 0.8, root + 19, 0.35))
        if bar % 2 == 0:
            for start, length, pitch in tune:
                notes.append(Note(b + start, length, pitch + (3 if bar % 8 >= 4 else 0), 0.8,
                                  0.5 if start % 1 else 0.1))
    return Piece("ballad", notes, lambda b: rubato(b, 16, 84, 0.1, 0.4), lambda b: phrase_arch(b, 16, 0.3, 0.95), 4,
                 pedal_every=4.0, pauses={16.0: 0.8, 32.0: 1.0, 48.0: 0.8})


PIECES = {make.__name__: make for make in (chorale, nocturne, waltz, etude, march, ballad)}


def score_seconds(piece: Piece, beats):
    """Seconds at each score beat: the tempo curve integrated on a fine grid, plus the pauses."""
    last = max(n.beat + n.beats for n in piece.notes) + 1.0
    grid = np.arange(0.0, last + 0.01, 0.01)
    seconds = np.concatenate([[0.0], np.cumsum(60.0 / np.array([piece.tempo(b) for b in grid[:-1]]) * 0.01)])
    seconds += sum(np.where(grid >= beat - 1e-9, pause, 0.0) for beat, pause in piece.pauses.items())
    return np.interp(beats, grid, seconds)


def performance(piece: Piece, seed: int = 0):
    """(seconds, message) pairs of the piece played: note ons and offs, pedal changes."""
    rng = np.random.default_rng(seed)
    events = []
    for note in piece.notes:
        on = score_seconds(piece, note.beat) + rng.normal(0.0, 0.008)  # a hand's timing
        off = score_seconds(piece, note.beat + note.beats)
        downbeat = 0.15 if note.beat % piece.beats_per_bar == 0 else 0.0
        loudness = piece.dynamics(note.beat) * (0.55 + 0.45 * note.velocity) + 0.25 * note.accent + downbeat
        velocity = int(np.clip(round(127 * loudness * (1.0 + rng.normal(0.0, 0.04))), 12, 127))
        events.append((max(0.0, on), mido.Message("note_on", note=note.pitch, velocity=velocity)))
        events.append((max(on + 0.03, off), mido.Message("note_off", note=note.pitch, velocity=64)))
    if piece.pedal_every > 0:
        last = max(n.beat for n in piece.notes)
        for beat in np.arange(0.0, last + piece.pedal_every, piece.pedal_every):
            change = score_seconds(piece, beat)
            events.append((change + 0.05, mido.Message("control_change", control=64, value=127)))
            events.append((change + 0.05 + 60.0 / piece.tempo(beat) * piece.pedal_every - 0.08,
                           mido.Message("control_change", control=64, value=0)))
    # Offs before ons at the same instant, so a repeated note sounds again.
    return sorted(events, key=lambda e: (e[0], e[1].type != "note_off"))


def write_midi(piece: Piece, path: Path, seed: int = 0):
    track = mido.MidiTrack()
    track.append(mido.MetaMessage("set_tempo", tempo=FILE_TEMPO, time=0))
    track.append(mido.Message("program_change", program=0, time=0))  # acoustic grand
    ticks_per_second = TICKS_PER_BEAT * 1_000_000 / FILE_TEMPO
    now = 0
    for seconds, message in performance(piece, seed):
        tick = int(round(seconds * ticks_per_second))
        track.append(message.copy(time=tick - now))
        now = tick
    track.append(mido.MetaMessage("end_of_track", time=TICKS_PER_BEAT))
    midi = mido.MidiFile(ticks_per_beat=TICKS_PER_BEAT)
    midi.tracks.append(track)
    path.parent.mkdir(parents=True, exist_ok=True)
    midi.save(path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="folder for NAME.mid")
    parser.add_argument("--only", nargs="*", choices=sorted(PIECES), help="these pieces (default: all)")
    args = parser.parse_args(argv)
    for name in args.only or PIECES:
        write_midi(PIECES[name](), args.out / f"{name}.mid")
        print(args.out / f"{name}.mid")
    return 0


if __name__ == "__main__":
    sys.exit(main())
