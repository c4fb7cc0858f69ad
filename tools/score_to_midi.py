#!/usr/bin/env python3
"""Writes a Standard MIDI File (type 1) from one of Cadenza's note encodings (tools/scores/*.txt;
the format is described at the top of tools/scores/traumerei.txt).

    tools/cadenza exec python3 tools/score_to_midi.py   # tools/scores/traumerei.txt -> godot_project/demo/music/traumerei.mid
    tools/cadenza exec python3 tools/score_to_midi.py SCORE.txt --out OUT.mid
    tools/cadenza exec python3 tools/score_to_midi.py --bars 9 --out OUT.mid   # the first 9 bars as played

Track 0 holds the tempo map (with the ritardandi and fermatas as tempo changes), the metre and the
key; every voice has a track and a MIDI channel of its own (Acoustic Grand Piano), with its notes,
velocities shaped by the swells, and the sustain pedal; mido (python3-mido, in the toolchain root)
writes the file. The output depends on the encoding alone, byte for byte, so the committed .mid can
be checked against it.
"""

import argparse
import functools
import io
import os
import re
import sys
import tempfile
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import mido

REPO = Path(__file__).resolve().parent.parent
DEFAULT_SCORE = REPO / "tools/scores/traumerei.txt"
DEFAULT_OUT = REPO / "godot_project/demo/music/traumerei.mid"

TICKS_PER_QUARTER = 480
PEDAL_DELAY = Fraction(1, 16)  # the pedal goes down this many beats after it is lifted (legato pedalling)
DOWNBEAT_ACCENT = 4  # velocity added to notes on a bar's first beat
DURATIONS = {"w": Fraction(4), "h": Fraction(2), "q": Fraction(1), "e": Fraction(1, 2), "s": Fraction(1, 4)}
PITCH_CLASSES = {"C": 0, "D": 2, "E": 4, "F": 5, "G": 7, "A": 9, "B": 11}
KEYS = {"C major": "C", "F major": "F", "Bb major": "Bb", "G major": "G", "D major": "D"}  # mido's names


class ScoreError(ValueError):
    def __init__(self, line, message):
        """`line`: the encoding's line the problem is on, or None for the score as a whole."""
        super().__init__(message if line is None else f"line {line}: {message}")


@dataclass
class Note:
    pitches: tuple  # MIDI note numbers; empty for a rest
    beats: Fraction
    tie: bool  # held into the voice's next note where it has the same pitches
    line: int


@dataclass
class Score:
    title: str = ""
    meter: tuple = (4, 4)
    key: str = "C"  # as mido names it
    repeat: tuple = None  # (first bar, last bar) played twice
    voices: dict = field(default_factory=dict)  # name -> base velocity, in track order
    tempos: list = field(default_factory=list)  # (score beat, bpm) in file order
    rits: list = field(default_factory=list)  # (from score beat, to score beat, from bpm, to bpm)
    fermatas: list = field(default_factory=list)  # (score beat, beats)
    swells: list = field(default_factory=list)  # (start, peak, end score beats, amount)
    pedal: dict = field(default_factory=dict)  # bar -> [beats within the bar]
    bars: dict = field(default_factory=dict)  # bar -> {voice: [Note]}

    def bar_beats(self, bar):
        """Quarter notes in `bar`: the upbeat (bar 0) is as long as its notes, the others a full bar."""
        if bar == 0:
            return sum((n.beats for n in next(iter(self.bars[0].values()))), Fraction(0))
        return Fraction(self.meter[0] * 4, self.meter[1])

    def bar_start(self, bar):
        """Score beat of `bar`'s first beat (repeats not unfolded)."""
        return sum((self.bar_beats(b) for b in range(bar)), Fraction(0))

    def performance_order(self):
        """The bars as played: the repeated ones twice."""
        order = []
        for bar in sorted(self.bars):
            order.append(bar)
            if self.repeat and bar == self.repeat[1]:
                order.extend(range(self.repeat[0], self.repeat[1] + 1))
        return order


def parse_pitch(text, line):
    match = re.fullmatch(r"([A-G])([#b]?)(-?\d)", text)
    if not match:
        raise ScoreError(line, f"'{text}' is not a pitch (letter, # or b, octave: C4, Bb3, F#5)")
    number = 12 * (int(match[3]) + 1) + PITCH_CLASSES[match[1]] + {"": 0, "#": 1, "b": -1}[match[2]]
    if not 0 <= number <= 127:
        raise ScoreError(line, f"'{text}' is outside MIDI's range")
    return number


def parse_note(token, line):
    tie = token.endswith("~")
    body = token[:-1] if tie else token
    if ":" not in body:
        raise ScoreError(line, f"'{token}' needs PITCHES:DURATION")
    pitches, duration = body.split(":", 1)
    dotted = duration.endswith(".")
    base = DURATIONS.get(duration[:-1] if dotted else duration)
    if base is None:
        raise ScoreError(line, f"'{token}': unknown duration '{duration}' (w h q e s, '.' to dot)")
    notes = () if pitches == "r" else tuple(parse_pitch(p, line) for p in pitches.split("+"))
    if tie and not notes:
        raise ScoreError(line, f"'{token}': a rest cannot be tied")
    return Note(notes, base * 3 / 2 if dotted else base, tie, line)


def parse_position(text, line):
    """BAR:BEAT as (bar, beat within it)."""
    match = re.fullmatch(r"(\d+):(\d+(?:\.\d+)?)", text)
    if not match:
        raise ScoreError(line, f"'{text}' is not a position BAR:BEAT")
    return int(match[1]), Fraction(match[2])


def parse_score(text):
    """The encoding as a Score; raises ScoreError naming the line of the first problem."""
    score = Score()
    positions = []  # (kind, index, (bar, beat), line): resolved to score beats once all bars are known
    for number, raw in enumerate(text.splitlines(), start=1):
        words = re.split(r"(?:^|\s)#", raw, maxsplit=1)[0].split()  # '#' in C#4 is no comment
        if not words:
            continue
        head, args = words[0], words[1:]
        try:
            if head == "title":
                score.title = raw.split(None, 1)[1].strip()
            elif head == "meter":
                numerator, denominator = args[0].split("/")
                score.meter = (int(numerator), int(denominator))
            elif head == "key":
                score.key = KEYS[" ".join(args)]
            elif head == "repeat":
                score.repeat = (int(args[0]), int(args[1]))
            elif head == "voice":
                score.voices[args[0]] = int(args[1])
            elif head == "tempo":
                positions.append(("tempo", len(score.tempos), parse_position(args[0], number), number))
                score.tempos.append([None, float(args[1])])
            elif head == "rit":
                positions.append(("rit", len(score.rits), parse_position(args[0], number), number))
                positions.append(("rit_end", len(score.rits), parse_position(args[1], number), number))
                score.rits.append([None, None, float(args[2]), float(args[3])])
            elif head == "fermata":
                positions.append(("fermata", len(score.fermatas), parse_position(args[0], number), number))
                score.fermatas.append([None, Fraction(args[1])])
            elif head == "swell":
                for i, arg in enumerate(args[:3]):
                    positions.append((f"swell{i}", len(score.swells), parse_position(arg, number), number))
                score.swells.append([None, None, None, float(args[3])])
            elif head == "pedal":
                score.pedal[int(args[0])] = [Fraction(a) for a in args[1:]]
            elif head.isdigit():
                bar, voice = int(head), args[0]
                if voice not in score.voices:
                    raise ScoreError(number, f"voice '{voice}' is not declared with a voice line")
                if voice in score.bars.get(bar, {}):
                    raise ScoreError(number, f"bar {bar} has voice '{voice}' twice")
                score.bars.setdefault(bar, {})[voice] = [parse_note(t, number) for t in args[1:]]
            else:
                raise ScoreError(number, f"unknown directive '{head}'")
        except (IndexError, KeyError, ValueError, ZeroDivisionError) as error:
            if isinstance(error, ScoreError):
                raise
            raise ScoreError(number, f"cannot read '{raw.strip()}' ({error!r})") from None
    check_bars(score)
    for kind, index, (bar, beat), line in positions:
        if bar not in score.bars or beat > score.bar_beats(bar):
            raise ScoreError(line, f"{bar}:{beat} is not in the score")
        at = score.bar_start(bar) + beat
        if kind == "tempo":
            score.tempos[index][0] = at
        elif kind in ("rit", "rit_end"):
            score.rits[index][0 if kind == "rit" else 1] = at
        elif kind == "fermata":
            score.fermatas[index][0] = at
        else:
            score.swells[index][int(kind[-1])] = at
    check_ties(score)
    return score


def check_bars(score):
    if sorted(score.bars) != list(range(len(score.bars))):
        raise ScoreError(None, f"bars must run 0, 1, 2, ... without gaps; found {sorted(score.bars)}")
    for bar, voices in score.bars.items():
        missing = [v for v in score.voices if v not in voices]
        if missing:
            raise ScoreError(None, f"bar {bar} lacks voice(s) {', '.join(missing)}")
    upbeat = {sum((n.beats for n in notes), Fraction(0)) for notes in score.bars[0].values()}
    if len(upbeat) != 1:
        raise ScoreError(score.bars[0][next(iter(score.voices))][0].line, "the upbeat's voices differ in length")
    for bar, voices in score.bars.items():
        for voice, notes in voices.items():
            total = sum((n.beats for n in notes), Fraction(0))
            if total != score.bar_beats(bar):
                raise ScoreError(notes[0].line if notes else None,
                                 f"bar {bar}, {voice}: {total} quarters, not {score.bar_beats(bar)}")
    if score.repeat and not (1 <= score.repeat[0] <= score.repeat[1] < len(score.bars)):
        raise ScoreError(None, f"repeat {score.repeat} is outside the bars")


def voice_sequence(score, voice):
    """The voice's notes in performance order."""
    return [note for bar in score.performance_order() for note in score.bars[bar][voice]]


def check_ties(score):
    for voice in score.voices:
        notes = voice_sequence(score, voice)
        for note, following in zip(notes, notes[1:] + [None]):
            if note.tie and (following is None or not set(note.pitches) & set(following.pitches)):
                raise ScoreError(note.line, f"{voice}: a tie to a note without the same pitch")


@dataclass
class Performed:
    voice: str
    pitch: int
    start: Fraction  # performance beats (quarters from the upbeat, repeats unfolded)
    beats: Fraction
    velocity: int


def swell_at(score, at):
    """Velocity added by the swells at score beat `at`: rising to each swell's peak, then falling."""
    added = 0.0
    for start, peak, end, amount in score.swells:
        if start <= at < peak:
            added += amount * float((at - start) / (peak - start))
        elif peak <= at < end:
            added += amount * float((end - at) / (end - peak))
    return added


def performance(score, bars=None):
    """(notes, bar occurrences): every struck note with its length (ties joined), and for each bar
    as played, (bar, performance beat of its start). With `bars`, only the first that many bars as
    played (the upbeat counts as one): an excerpt, a note tied past its end ending with it."""
    occurrences, clock = [], Fraction(0)
    for bar in score.performance_order()[:bars]:
        occurrences.append((bar, clock))
        clock += score.bar_beats(bar)
    notes = []
    for voice, base_velocity in score.voices.items():
        sounding = {}  # pitch -> Performed still held by a tie
        for bar, bar_start in occurrences:
            at = Fraction(0)
            for note in score.bars[bar][voice]:
                start = bar_start + at
                for pitch in note.pitches:
                    if pitch in sounding:
                        sounding[pitch].beats += note.beats
                        continue
                    velocity = base_velocity + swell_at(score, score.bar_start(bar) + at)
                    velocity += DOWNBEAT_ACCENT if at == 0 and bar > 0 else 0
                    held = Performed(voice, pitch, start, note.beats, max(1, min(127, round(velocity))))
                    notes.append(held)
                    sounding[pitch] = held
                sounding = {p: sounding[p] for p in note.pitches if note.tie}
                at += note.beats
    return shared_heads_once(notes, list(score.voices)), occurrences


def shared_heads_once(notes, voice_order):
    """One key for a note head two voices share (same pitch, same moment): the longer note, else
    the earlier voice's."""
    kept = {}
    for note in notes:
        key = (note.pitch, note.start)
        other = kept.get(key)
        if other is None or (note.beats, -voice_order.index(note.voice)) > (other.beats, -voice_order.index(other.voice)):
            kept[key] = note
    return sorted(kept.values(), key=lambda n: (n.start, voice_order.index(n.voice), n.pitch))


def tempo_at(score, at):
    """Quarter notes a minute at score beat `at`: the last tempo or ritardando step, halved in a fermata."""
    points = sorted([(t, bpm) for t, bpm in score.tempos] + rit_steps(score))
    bpm = next((b for t, b in reversed(points) if t <= at), None)
    if bpm is None:
        raise ScoreError(None, "no tempo at the start")
    if any(start <= at < start + beats for start, beats in score.fermatas):
        bpm /= 2
    return bpm


def rit_steps(score):
    steps = []
    for start, end, first, last in score.rits:
        count = int((end - start) / Fraction(1, 2))
        for k in range(count):
            steps.append((start + k * Fraction(1, 2), first + (last - first) * k / max(1, count - 1)))
    return steps


def tempo_changes(score, occurrences):
    """(performance beat, bpm) wherever the tempo changes, repeats unfolded: each bar as played
    takes the score's tempo at its start, and every change inside it."""
    inner = sorted({t for t, _ in score.tempos} | {t for t, _ in rit_steps(score)} |
                   {f for s, b in score.fermatas for f in (s, s + b)})
    changes = []
    for bar, bar_start in occurrences:
        first = score.bar_start(bar)
        for at in [first] + [t for t in inner if first < t < first + score.bar_beats(bar)]:
            bpm = tempo_at(score, at)
            if not changes or changes[-1][1] != bpm:
                changes.append((bar_start + at - first, bpm))
    return changes


def seconds_at(changes, beat):
    """Seconds from the start to performance beat `beat` under the tempo changes."""
    seconds, previous_beat, bpm = 0.0, Fraction(0), changes[0][1]
    for at, next_bpm in changes[1:]:
        if at >= beat:
            break
        seconds += float(at - previous_beat) * 60.0 / stored_bpm(bpm)
        previous_beat, bpm = at, next_bpm
    return seconds + float(beat - previous_beat) * 60.0 / stored_bpm(bpm)


def microseconds_per_quarter(bpm):
    return round(60_000_000 / bpm)


def stored_bpm(bpm):
    """The tempo as a MIDI file holds it (whole microseconds a quarter), as bpm."""
    return 60_000_000 / microseconds_per_quarter(bpm)


def pedal_changes(score, occurrences):
    """Performance beats where the pedal is changed: each listed beat of each bar as played (beat 0
    where a bar has no pedal line; none where its line lists no beats)."""
    return [bar_start + beat for bar, bar_start in occurrences for beat in score.pedal.get(bar, [Fraction(0)])]


def ticks(beats):
    value = beats * TICKS_PER_QUARTER
    if value.denominator != 1:
        raise ScoreError(None, f"{beats} quarters is not a whole number of ticks")
    return int(value)


def track(events):
    """A mido track from (tick, order, message): sorted by tick, then order (note-offs before
    note-ons), each message timed from the one before."""
    out, previous = mido.MidiTrack(), 0
    for tick, _, message in sorted(events, key=lambda e: (e[0], e[1])):
        out.append(message.copy(time=tick - previous))
        previous = tick
    return out


def text(value):
    """mido writes text events as Latin-1; this keeps them UTF-8, as the file always had them."""
    return value.encode("utf-8").decode("latin-1")


def write_smf(score, bars=None):
    """The Standard MIDI File, type 1, as bytes; of the first `bars` bars as played if given."""
    notes, occurrences = performance(score, bars)
    changes = tempo_changes(score, occurrences)
    end = max(n.start + n.beats for n in notes)
    conductor = [(0, 0, mido.MetaMessage("track_name", name=text(score.title)))]
    conductor.append((0, 1, mido.MetaMessage("time_signature", numerator=score.meter[0],
                                             denominator=score.meter[1], clocks_per_click=24,
                                             notated_32nd_notes_per_beat=8)))
    conductor.append((0, 2, mido.MetaMessage("key_signature", key=score.key)))
    for at, bpm in changes:
        conductor.append((ticks(at), 3, mido.MetaMessage("set_tempo", tempo=microseconds_per_quarter(bpm))))
    midi = mido.MidiFile(type=1, ticks_per_beat=TICKS_PER_QUARTER)
    midi.tracks.append(track(conductor))
    pedals = pedal_changes(score, occurrences)
    for channel, voice in enumerate(score.voices):
        pedal = functools.partial(mido.Message, "control_change", channel=channel, control=64)
        events = [(0, 0, mido.MetaMessage("track_name", name=text(voice))),
                  (0, 1, mido.Message("program_change", channel=channel, program=0))]
        down = False
        for at in pedals:
            if down:
                events.append((ticks(at), 2, pedal(value=0)))
            events.append((ticks(at + PEDAL_DELAY), 2, pedal(value=127)))
            down = True
        if down:
            events.append((ticks(end), 4, pedal(value=0)))
        for note in (n for n in notes if n.voice == voice):
            events.append((ticks(note.start), 3, mido.Message("note_on", channel=channel, note=note.pitch,
                                                              velocity=note.velocity)))
            events.append((ticks(note.start + note.beats), 1, mido.Message("note_off", channel=channel,
                                                                           note=note.pitch, velocity=0)))
        midi.tracks.append(track(events))
    out = io.BytesIO()
    midi.save(file=out)
    return out.getvalue()


def write_atomically(path, data):
    """Writes beside `path` and renames, so a reader never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(data)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("score", nargs="?", type=Path, default=DEFAULT_SCORE)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--bars", type=int, help="only the first BARS bars as played (the upbeat counts as one)")
    args = parser.parse_args(argv)
    if args.bars is not None and args.bars < 1:
        parser.error("--bars needs at least one bar")
    try:
        score = parse_score(args.score.read_text(encoding="utf-8"))
        data = write_smf(score, args.bars)
    except (OSError, ScoreError) as error:
        print(f"score_to_midi: {args.score}: {error}", file=sys.stderr)
        return 1
    write_atomically(args.out, data)
    notes, occurrences = performance(score, args.bars)
    seconds = seconds_at(tempo_changes(score, occurrences), max(n.start + n.beats for n in notes))
    print(f"score_to_midi: {len(occurrences)} bars, {len(notes)} notes, {seconds:.1f} s -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
