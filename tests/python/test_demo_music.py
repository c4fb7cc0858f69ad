"""The demo's music: the note encoding of Schumann's Träumerei (tools/scores/traumerei.txt), the MIDI
file tools/score_to_midi.py makes of it (committed, and checked to be exactly what the script makes),
and build/tools/cadenza-render, the build machine's tool that plays MIDI into WAV (FluidSynth)."""

import fnmatch
import json
import subprocess
import sys
import wave
from pathlib import Path

import mido
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import score_to_midi  # noqa: E402

SCORE = REPO / "tools/scores/traumerei.txt"
MIDI = REPO / "godot_project/demo/music/traumerei.mid"
# The addon example's music: the upbeat and bars 1-8, the opening up to the repeat.
EXCERPT = REPO / "godot_project/addons/cadenza/examples/music/traumerei_opening.mid"
EXCERPT_BARS = 9
RENDER = REPO / "build/tools/cadenza-render"
# aubio flags an onset 40-50 ms after it (core/features/audio_analyzer.h), within a 10 ms frame.
ONSET_LATENCY = (0.0, 0.1)


@pytest.fixture(scope="module")
def score():
    return score_to_midi.parse_score(SCORE.read_text(encoding="utf-8"))


def onset_seconds(score):
    """The moments notes start, in seconds, as the MIDI file's tempo map places them."""
    notes, occurrences = score_to_midi.performance(score)
    changes = score_to_midi.tempo_changes(score, occurrences)
    return np.array(sorted({score_to_midi.seconds_at(changes, n.start) for n in notes}))


def feature_column(cli, source, out, name):
    proc = subprocess.run([str(cli), "features", str(source), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    schema = json.loads(out.with_name(out.stem + ".schema.json").read_text())
    index = next(c["index"] for c in schema["channels"] if c["name"] == name)
    return np.load(out)[:, index], schema["frame_rate"]


def render(midi, out, *options):
    assert RENDER.exists(), "tools/cadenza build builds it"
    return subprocess.run([str(RENDER), str(midi), "--out", str(out), *map(str, options)],
                          capture_output=True, text=True, timeout=120)


def small_midi(path, notes, ticks_per_quarter=96):
    """A format-0 file at 120 BPM: notes are (start beat, beats, pitch)."""
    events = []
    for start, beats, pitch in notes:
        events.append((round(start * ticks_per_quarter), 1, mido.Message("note_on", note=pitch, velocity=90)))
        events.append((round((start + beats) * ticks_per_quarter), 0, mido.Message("note_off", note=pitch, velocity=0)))
    midi = mido.MidiFile(type=0, ticks_per_beat=ticks_per_quarter)
    midi.tracks.append(score_to_midi.track(events))
    midi.save(path)
    return path


# --- the encoding --------------------------------------------------------------------------------

def test_every_voice_fills_every_bar(score):
    assert sorted(score.bars) == list(range(25)), "the upbeat and 24 bars"
    assert list(score.voices) == ["melody", "alto", "tenor", "bass"]
    for bar, voices in score.bars.items():
        for voice, notes in voices.items():
            assert sum(n.beats for n in notes) == (1 if bar == 0 else 4), f"bar {bar}, {voice}"


def test_the_melody_is_traumereis(score):
    melody = [n for bar in sorted(score.bars) for n in score.bars[bar]["melody"]]
    tops = [max(n.pitches) for n in melody if n.pitches]
    # The upbeat C, then F rising through the F major arpeggio to F5 (C4 = 60).
    assert tops[:8] == [60, 65, 65, 64, 65, 69, 72, 77]
    assert min(tops) == 60 and max(tops) == 82, "from middle C to the Bb5 of bar 14"
    assert max(max(n.pitches) for n in score.bars[6]["melody"] if n.pitches) == 81, "bar 6 reaches A5"
    last = [n for n in score.bars[24]["melody"] if n.pitches][-1]
    assert max(last.pitches) == 65, "it ends on F"
    # Bars 17-20 bring the opening back unchanged, in every voice.
    def notes(bar, voice):
        return [(n.pitches, n.beats, n.tie) for n in score.bars[bar][voice]]

    for bar in range(17, 21):
        assert all(notes(bar, v) == notes(bar - 16, v) for v in score.voices), f"bar {bar}"


def test_bars_one_to_eight_are_played_twice(score):
    order = score.performance_order()
    assert score.repeat == (1, 8)
    assert order == [0, *range(1, 9), *range(1, 9), *range(9, 25)]


def test_encoding_errors_name_their_line():
    text = SCORE.read_text(encoding="utf-8")
    short = text.replace("3  bass   C3:q C3:h A2:e C3:e", "3  bass   C3:q C3:h A2:e")
    with pytest.raises(score_to_midi.ScoreError, match=r"line \d+: bar 3, bass: 7/2 quarters, not 4"):
        score_to_midi.parse_score(short)
    dangling = text.replace("1  tenor  r:q C3+A3:h.~", "1  tenor  r:q D3+B3:h.~")
    with pytest.raises(score_to_midi.ScoreError, match="tenor: a tie to a note without the same pitch"):
        score_to_midi.parse_score(dangling)
    with pytest.raises(score_to_midi.ScoreError, match="'H4' is not a pitch"):
        score_to_midi.parse_score(text.replace("0  melody C4:q", "0  melody H4:q"))


def test_ties_hold_notes_and_shared_note_heads_sound_once(score):
    notes, occurrences = score_to_midi.performance(score)
    start_of = dict((bar, at) for bar, at in reversed(occurrences))  # each bar's first playing
    bass_f2 = [n for n in notes if n.voice == "bass" and n.pitch == 41 and n.start == start_of[1]]
    assert len(bass_f2) == 1 and bass_f2[0].beats == 5, "F2 tied from bar 1 into bar 2's first beat"
    heads = [(n.pitch, n.start) for n in notes]
    assert len(heads) == len(set(heads))
    # Bar 4's last beat: the melody's upbeat C4 and the alto's C4 are one key.
    upbeat = [n for n in notes if n.pitch == 60 and n.start == start_of[4] + 3]
    assert len(upbeat) == 1


# --- the MIDI file -------------------------------------------------------------------------------

def test_the_committed_midi_is_what_the_script_writes(score, tmp_path):
    out = tmp_path / "traumerei.mid"
    assert score_to_midi.main([str(SCORE), "--out", str(out)]) == 0
    assert out.read_bytes() == MIDI.read_bytes(), "run tools/cadenza exec python3 tools/score_to_midi.py and commit the .mid"
    assert out.read_bytes() == score_to_midi.write_smf(score)


def test_the_committed_excerpt_is_the_opening_as_the_script_writes_it(score, tmp_path):
    out = tmp_path / "opening.mid"
    assert score_to_midi.main([str(SCORE), "--bars", str(EXCERPT_BARS), "--out", str(out)]) == 0
    assert out.read_bytes() == EXCERPT.read_bytes(), ("run tools/cadenza exec python3 tools/score_to_midi.py "
                                                      f"--bars {EXCERPT_BARS} --out {EXCERPT.relative_to(REPO)}")
    # The opening as the whole piece plays it, note for note, ending with bar 8.
    whole, _ = score_to_midi.performance(score)
    opening, occurrences = score_to_midi.performance(score, EXCERPT_BARS)
    assert [bar for bar, _ in occurrences] == list(range(EXCERPT_BARS))
    end = occurrences[-1][1] + score.bar_beats(occurrences[-1][0])
    assert [(n.pitch, n.start) for n in opening] == [(n.pitch, n.start) for n in whole if n.start < end]
    assert max(n.start + n.beats for n in opening) == end, "nothing sounds past the excerpt's end"
    seconds = score_to_midi.seconds_at(score_to_midi.tempo_changes(score, occurrences), end)
    assert 20 <= seconds <= 30, seconds


def test_the_tempo_map_slows_for_the_ritardandi_and_fermatas(score):
    _, occurrences = score_to_midi.performance(score)
    changes = score_to_midi.tempo_changes(score, occurrences)
    tempos = [bpm for _, bpm in changes]
    assert changes[0] == (0, 72)
    assert min(tempos) < 36, "the last fermata"
    bar22 = dict(occurrences[::-1])[22]
    assert [bpm for at, bpm in changes if at == bar22] == [36], "the fermata of bar 22 halves the tempo"
    seconds = score_to_midi.seconds_at(changes, max(n.start + n.beats for n in score_to_midi.performance(score)[0]))
    beats = sum(score.bar_beats(b) for b in score.performance_order())
    assert seconds > float(beats) * 60 / 72, "slower than a steady tempo"


def test_our_smf_reader_reads_every_onset_at_its_time(cli, score, tmp_path):
    onset, rate = feature_column(cli, MIDI, tmp_path / "notes.npy", "onset")
    times = onset_seconds(score)
    notes, occurrences = score_to_midi.performance(score)
    end = score_to_midi.seconds_at(score_to_midi.tempo_changes(score, occurrences),
                                   max(n.start + n.beats for n in notes))
    assert abs(len(onset) / rate - end) < 2.0 / rate, "the file lasts as long as its tempo map says"
    flagged = np.flatnonzero(onset > 0.5) / rate
    assert len(flagged) == len(times)
    assert np.max(np.abs(flagged - times)) <= 1.0 / rate


# --- rendering -----------------------------------------------------------------------------------

def test_the_rendered_piece_has_its_onsets_where_the_notes_start(cli, score, tmp_path):
    wav = tmp_path / "traumerei.wav"
    proc = render(MIDI, wav, "--quiet")
    assert proc.returncode == 0, proc.stderr
    onset, rate = feature_column(cli, wav, tmp_path / "audio.npy", "onset")
    heard = np.flatnonzero(onset > 0.5) / rate
    times = onset_seconds(score)

    def agreement(expected):
        lo, hi = ONSET_LATENCY
        precision = np.mean([np.any((t - expected >= lo) & (t - expected <= hi)) for t in heard])
        recall = np.mean([np.any((heard - t >= lo) & (heard - t <= hi)) for t in expected])
        return precision, recall

    precision, recall = agreement(times)
    assert precision >= 0.9 and recall >= 0.9, (precision, recall)
    # The check can tell: the same notes a quarter of a second late do not match.
    assert max(agreement(times + 0.25)) < 0.3


def test_render_writes_16_bit_mono_wav_as_long_as_the_music(tmp_path):
    midi = small_midi(tmp_path / "two.mid", [(0, 1, 60), (2, 1, 67)])  # 1.5 s at 120 BPM
    out = tmp_path / "two.wav"
    proc = render(midi, out)
    assert proc.returncode == 0, proc.stderr
    assert "44100 Hz, mono, 16-bit" in proc.stderr
    with wave.open(str(out)) as w:
        assert (w.getnchannels(), w.getsampwidth(), w.getframerate()) == (1, 2, 44100)
        samples = np.frombuffer(w.readframes(w.getnframes()), "<i2").astype(float) / 32768
    assert len(samples) == int(np.ceil((1.5 + 2.0) * 44100)), "the music and 2 s of release"
    assert np.max(np.abs(samples)) == pytest.approx(0.708, abs=0.001), "the peak at -3 dBFS"
    envelope = [np.sqrt(np.mean(samples[int(a * 44100):int(b * 44100)] ** 2)) for a, b in
                ((0.0, 0.4), (0.55, 0.95), (1.02, 1.4), (3.2, 3.5))]
    assert envelope[0] > 0.01 and envelope[2] > 0.01, "the two notes"
    assert envelope[1] < envelope[0] / 3, "the gap between them"
    assert envelope[3] < envelope[2] / 30, "silence at the end"
    rate = render(midi, tmp_path / "low.wav", "--rate", "22050", "--quiet")
    assert rate.returncode == 0 and wave.open(str(tmp_path / "low.wav")).getframerate() == 22050


def test_render_is_deterministic(tmp_path):
    midi = small_midi(tmp_path / "chord.mid", [(0, 2, 60), (0, 2, 64), (0.5, 2, 67), (1, 1, 72)])
    first, second = tmp_path / "a.wav", tmp_path / "b.wav"
    assert render(midi, first, "--quiet").returncode == 0
    assert render(midi, second, "--quiet").returncode == 0
    assert first.read_bytes() == second.read_bytes()


def test_render_refuses_bad_input_and_leaves_no_file(tmp_path):
    out = tmp_path / "out.wav"
    missing = render(tmp_path / "nothing.mid", out)
    assert missing.returncode == 1 and "nothing.mid' is not a readable MIDI file" in missing.stderr
    text = tmp_path / "notes.mid"
    text.write_text("these are not notes\n")
    assert "is not a readable MIDI file" in render(text, out).stderr
    truncated = tmp_path / "truncated.mid"
    truncated.write_bytes(MIDI.read_bytes()[:100])
    cut = render(truncated, out)
    assert cut.returncode == 1 and "byte" in cut.stderr, cut.stderr
    assert render(MIDI, tmp_path / "out.mp3").returncode == 2, "only WAV"
    assert render(MIDI, out, "--rate", "1000").returncode == 2
    assert render(MIDI, out, "--stereo").returncode == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.mid", "truncated.mid"]


def test_a_failed_write_keeps_the_previous_file(tmp_path):
    midi = small_midi(tmp_path / "one.mid", [(0, 1, 60)])
    out = tmp_path / "out.wav"
    out.write_bytes(b"previous")
    blocked = tmp_path / "out.wav.partial"
    blocked.mkdir()  # the temporary file cannot be made
    proc = render(midi, out)
    assert proc.returncode == 1 and "cannot write" in proc.stderr
    assert out.read_bytes() == b"previous"
    blocked.rmdir()
    assert render(midi, out, "--quiet").returncode == 0
    assert out.read_bytes()[:4] == b"RIFF" and not blocked.exists()


@pytest.mark.parametrize("midi, bars", [(MIDI, None), (EXCERPT, EXCERPT_BARS)], ids=["demo", "example"])
def test_build_renders_the_music(score, midi, bars):
    """`tools/cadenza build` renders each .wav beside its MIDI file; it is git-ignored, never committed."""
    wav = midi.with_suffix(".wav")
    assert wav.exists(), "tools/cadenza build renders it"
    with wave.open(str(wav)) as w:
        seconds = w.getnframes() / w.getframerate()
    notes, occurrences = score_to_midi.performance(score, bars)
    end = score_to_midi.seconds_at(score_to_midi.tempo_changes(score, occurrences),
                                   max(n.start + n.beats for n in notes))
    assert seconds == pytest.approx(end + 2.0, abs=0.05)
    patterns = (REPO / ".gitignore").read_text().splitlines()
    assert any(fnmatch.fnmatch("/" + str(wav.relative_to(REPO)), p) for p in patterns), "it stays out of git"
