#!/usr/bin/env python3
"""Checks Cadenza's feature engine against reference implementations, and writes a report.

    tools/cadenza exec python3 training/validate_features.py [--out build/validation] [--quick] [--cli PATH]

What it compares (the engine is run through its own CLI, `cadenza-cli features`, so what is checked
is exactly what the training pipeline gets):

  (a) MFCC and RMS against librosa, twice: "matched" reproduces the engine's analysis with librosa's
      mel filter bank and DCT (same framing, window, magnitude spectrum, log10), which should agree
      to float precision; "standard" is librosa's usual MFCC (power spectrum, 10*log10, top_db=80,
      centred frames), which differs in documented ways (see MFCC_DIFFERENCES) and is compared by
      per-coefficient Pearson correlation.
  (b) pitch against librosa.pyin on monophonic material: gross error rate (|difference| > 0.5
      semitone) on frames both call voiced, octave errors, voicing agreement, and both against the
      notes that were played.
  (c) tempo on steady material and beat tracking against annotated beats (mir_eval F-measure),
      with librosa.beat.beat_track on the same audio for context.

The material is made here, deterministically (fixed seeds): tones, click tracks, melodies, and a
multi-instrument mix with swing, tempo drift and humanised timing. Where FluidSynth (libfluidsynth,
a dependency of the project) and Debian's FluidR3 General MIDI soundfont are present, the same
scores are also rendered with sampled real instruments. No annotated real recording is used: none
was found in what the project's package registries ship (see training/README.md).

Nothing here sets pass/fail thresholds; the numbers are printed and written to
OUT/validation.json and OUT/validation.md. tests/python/test_validate_features.py runs the quick
part and asserts loose bounds.
"""

from __future__ import annotations

import argparse
import ctypes
import ctypes.util
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as a script, the repository is not on the path
from training.wav import write_wav  # noqa: E402

REPO = Path(__file__).resolve().parents[1]

MFCC_COUNT = 16
MEL_BANDS = 40
MEL_MAX_HZ = 8000.0
AUBIO_LOG_FLOOR = 2e-42  # aubio's VERY_SMALL_NUMBER: log10 of a mel band is taken of max(band, this)

MFCC_DIFFERENCES = [
    "log: the engine (aubio) takes log10 of mel band energies; librosa takes 10*log10 (power_to_db), "
    "a factor of 10 (20 in magnitude terms) that correlation ignores",
    "power vs magnitude: aubio's mel bands sum the magnitude spectrum |X|; librosa's default sums |X|^2, "
    "so log(sum w|X|^2) is not a multiple of log(sum w|X|) and the shapes differ slightly",
    "floor: aubio floors bands at 2e-42 (log10 = -41.7, so digital silence gives MFCC0 = -263.7); librosa "
    "clips at top_db=80 below the loudest frame",
    "mel filters: both use the Slaney mel scale with area-normalised (slaney) triangles over 0..8000 Hz; "
    "aubio's triangles treat bins at the band edges slightly differently",
    "framing: the engine's window ends at the frame's instant, sample ceil(k*sr/fps) (causal); librosa "
    "centres frames (center=True) with zero padding; the standard comparison shifts librosa by the half "
    "window to line frames up, which leaves a sub-hop offset",
    "window: the engine uses a periodic Hann window of 2*hop samples (hop = power of two nearest 11.6 ms) at "
    "its analysis rate, which from 40 kHz up is the input's halved (a 47-tap half-band filter per halving) "
    "until below 40 kHz: 512 samples at 22.05/24 kHz for 44.1/48 kHz input; the standard comparison uses "
    "the same window length in time at the input's rate (n_fft 1024 at 44.1/48 kHz; librosa's default "
    "would be 2048)",
    "DCT: both orthonormal type-II; the engine keeps coefficients 0..15 of 40",
]


# ----------------------------------------------------------------------------------------------
# The engine, through its CLI


def default_cli() -> Path:
    """The newer of the release and debug builds (both compute the same features)."""
    built = [p for p in (REPO / "build" / v / "cadenza-cli" for v in ("template_release", "template_debug"))
             if p.exists()]
    return max(built, key=lambda p: p.stat().st_mtime) if built else REPO / "build" / "template_debug" / "cadenza-cli"


@dataclass
class Features:
    values: np.ndarray  # frames x channels, float32
    schema: dict
    index: dict  # channel name -> column

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.index[name]]

    @property
    def fps(self) -> int:
        return int(self.schema["frame_rate"])

    @property
    def times(self) -> np.ndarray:
        return np.arange(len(self.values)) / self.fps

    @property
    def sr(self) -> int:
        return int(self.schema["sample_rate"])

    @property
    def halvings(self) -> int:
        """How often the engine halved the input's rate to its analysis rate."""
        return int(self.schema["halvings"])

    @property
    def analysis_rate(self) -> int:
        return self.sr >> self.halvings

    @property
    def hop(self) -> int:
        """The engine's analysis hop in samples of the input rate (the schema's hop_samples are at
        the analysis rate)."""
        return int(self.schema["hop_samples"]) << self.halvings

    @property
    def window(self) -> int:
        """The engine's analysis window, two hops, in samples of the input rate."""
        return 2 * self.hop

    @property
    def halfband_taps(self) -> np.ndarray:
        """The half-band low-pass of each of the engine's halvings."""
        return np.asarray(self.schema["halfband_taps"], dtype=np.float64)

    def mfcc(self) -> np.ndarray:
        return np.stack([self[f"mfcc_{i}"] for i in range(MFCC_COUNT)], axis=1)


def engine_features(cli: Path, wav: Path, fps: int = 100, delta: str = "causal") -> Features:
    out = wav.with_suffix(f".fps{fps}.{delta}.npy")
    subprocess.run([str(cli), "features", str(wav), "--out", str(out), "--fps", str(fps), "--delta", delta,
                    "--quiet"], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    schema_path = out.with_name(out.stem + ".schema.json")
    schema = json.loads(schema_path.read_text())
    values = np.load(out)
    out.unlink()
    schema_path.unlink()
    return Features(values, schema, {c["name"]: c["index"] for c in schema["channels"]})


# ----------------------------------------------------------------------------------------------
# Audio files and the engine's framing, as the schema of its features says it


def analysed_signal(y: np.ndarray, feats: Features) -> np.ndarray:
    """The engine's signal at its analysis rate: each halving filters with the schema's half-band
    taps (causal, zeros before the start) and keeps the samples at odd indices, the second of every
    pair."""
    for _ in range(feats.halvings):
        y = np.convolve(y, feats.halfband_taps)[: len(y)][1::2]
    return y


def frame_ends(n_frames: int, sr: int, fps: int) -> np.ndarray:
    return (np.arange(n_frames, dtype=np.int64) * sr) // fps


def engine_windows(y: np.ndarray, feats: Features, n_frames: int) -> np.ndarray:
    """The engine's analysis windows: at the analysis rate, frame k's 2*hop samples end after the
    samples made from the input up to sample ceil(k*sr/fps); samples before the start are zeros."""
    y = analysed_signal(y, feats)
    window = feats.window >> feats.halvings
    padded = np.concatenate([np.zeros(window), y])
    starts = frame_ends(n_frames, feats.sr, feats.fps) >> feats.halvings  # in padded coordinates: where they end
    return padded[starts[:, None] + np.arange(window)[None, :]]


# ----------------------------------------------------------------------------------------------
# Material: deterministic synthetic audio with its ground truth

NOTE_NAMES = ["C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"]


@dataclass
class Note:
    start: float
    end: float
    pitch: int  # MIDI note
    velocity: int = 90
    part: str = "lead"  # lead, bass, pad, kick, snare, hat, openhat


@dataclass
class Piece:
    name: str
    sr: int
    y: np.ndarray
    notes: list = field(default_factory=list)
    beats: np.ndarray | None = None
    tempo: float | None = None  # BPM where steady
    description: str = ""


def midi_to_hz(m):
    return 440.0 * 2.0 ** ((np.asarray(m, dtype=np.float64) - 69.0) / 12.0)


def noise_floor(n: int, rng, db: float = -70.0) -> np.ndarray:
    return rng.standard_normal(n) * 10 ** (db / 20)


def harmonic_tone(f0: np.ndarray, sr: int, amplitudes, phase0: float = 0.0) -> np.ndarray:
    """A harmonic tone following the instantaneous frequency f0 (per sample), harmonics above
    Nyquist dropped."""
    phase = 2 * np.pi * np.cumsum(f0) / sr + phase0
    y = np.zeros_like(f0)
    for h, a in enumerate(amplitudes, start=1):
        if a == 0.0:
            continue
        audible = (h * f0) < 0.45 * sr
        y += a * np.sin(h * phase) * audible
    return y


def adsr(n: int, sr: int, attack=0.02, decay=0.08, sustain=0.7, release=0.06) -> np.ndarray:
    t = np.arange(n) / sr
    dur = n / sr
    env = np.where(t < attack, t / attack,
                   np.where(t < attack + decay, 1 - (1 - sustain) * (t - attack) / decay, sustain))
    tail = np.clip((dur - t) / release, 0, 1)
    return env * tail


def random_melody(rng, duration: float, low=55, high=84, rests=True) -> list[Note]:
    """Notes of a major scale in a stepwise-leaning random walk, 120..700 ms long, with some rests."""
    key = int(rng.integers(0, 12))
    scale = [p for p in range(low, high + 1) if (p - key) % 12 in (0, 2, 4, 5, 7, 9, 11)]
    notes, t, i = [], 0.15, len(scale) // 2
    while t < duration - 0.2:
        length = float(rng.choice([0.12, 0.18, 0.25, 0.35, 0.5, 0.7]))
        if rests and rng.random() < 0.12:
            t += float(rng.choice([0.1, 0.25, 0.4]))
            continue
        i = int(np.clip(i + rng.choice([-3, -2, -1, -1, 0, 1, 1, 2, 3, 5, -5]), 0, len(scale) - 1))
        end = min(t + length, duration - 0.1)
        gap = float(rng.choice([0.0, 0.0, 0.02, 0.05]))  # legato or slightly detached
        notes.append(Note(t, end - gap, scale[i], int(rng.integers(70, 115))))
        t = end
    return notes


def synth_melody(sr: int, notes: list[Note], rng, duration: float, timbre="reed", vibrato_cents=25.0,
                 noise_db=-70.0) -> np.ndarray:
    n = int(duration * sr)
    y = noise_floor(n, rng, noise_db)
    timbres = {"reed": [1, 0.6, 0.45, 0.3, 0.25, 0.18, 0.12, 0.1, 0.06, 0.05],
               "flute": [1, 0.25, 0.08, 0.03],
               "string": [1 / h for h in range(1, 16)],
               "voice": [1, 0.5, 0.9, 0.3, 0.4, 0.1, 0.15, 0.05]}
    for note in notes:
        a, b = int(note.start * sr), min(int(note.end * sr), n)
        if b <= a:
            continue
        t = np.arange(b - a) / sr
        cents = vibrato_cents * np.sin(2 * np.pi * 5.3 * t + rng.random() * 6.28) * np.clip(t / 0.25, 0, 1)
        f0 = midi_to_hz(note.pitch) * 2 ** (cents / 1200)
        tone = harmonic_tone(f0, sr, timbres[timbre], rng.random() * 6.28)
        y[a:b] += 0.25 * (note.velocity / 127) * adsr(b - a, sr) * tone
    return y


def click_track(sr: int, bpm: float, duration: float, rng, noise_db: float | None = -60.0,
                first=0.5) -> tuple[np.ndarray, np.ndarray]:
    """Short clicks (50 ms decaying 1.5 kHz blip with noise) on every beat, over a noise floor at
    `noise_db` dBFS, or over digital silence when it is None."""
    n = int(duration * sr)
    y = noise_floor(n, rng, noise_db) if noise_db is not None else np.zeros(n)
    beats = np.arange(first, duration - 0.1, 60.0 / bpm)
    length = int(0.05 * sr)
    env = np.exp(-np.arange(length) / (0.008 * sr))
    blip = (0.3 * rng.standard_normal(length) + 0.5 * np.sin(2 * np.pi * 1500 * np.arange(length) / sr)) * env
    for b in beats:
        i = int(round(b * sr))
        m = min(length, n - i)
        y[i:i + m] += blip[:m]
    return y, beats


def tempo_curve_beats(duration: float, bpm: float, drift: float, period: float, first=0.3) -> np.ndarray:
    """Beat times of a tempo bpm*(1 + drift*sin(2 pi t / period)), the first at `first` seconds."""
    grid = np.arange(0.0, duration + 5.0, 0.0005)
    rate = bpm / 60.0 * (1 + drift * np.sin(2 * np.pi * grid / period))
    phase = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(grid))])
    beats = np.interp(np.arange(0, phase[-1]), phase, grid) + first
    return beats[beats < duration - 0.5]


def band_score(beats: np.ndarray, rng, swing=0.62, jitter=0.008, duration=60.0) -> list[Note]:
    """A four-piece pop/funk score on the given beats (4/4): drums with swung eighth hats, a bass line,
    sustained chords and a lead melody, with humanised timing (Gaussian jitter, `jitter` s) and
    velocities. The beats themselves are the annotation; the performance is off the grid by the jitter
    and the swing."""
    notes = []
    key = 45 + int(rng.integers(0, 7))  # A2..D#3 bass register
    progression = [0, 9, 5, 7]  # I vi IV V
    scale = [0, 2, 4, 5, 7, 9, 11]

    def jit():
        return float(rng.normal(0.0, jitter))

    for b in range(len(beats) - 1):
        t0, t1 = beats[b], beats[b + 1]
        ibi = t1 - t0
        beat_in_bar = b % 4
        bar = b // 4
        root = key + progression[bar % 4]
        # drums
        if beat_in_bar in (0, 2) or (beat_in_bar == 1 and rng.random() < 0.3):
            kick_t = t0 if beat_in_bar != 1 else t0 + swing * ibi
            notes.append(Note(kick_t + jit(), kick_t + 0.2, 36, int(rng.integers(100, 120)), "kick"))
        if beat_in_bar in (1, 3):
            notes.append(Note(t0 + jit(), t0 + 0.15, 38, int(rng.integers(95, 118)), "snare"))
        for k, offset in enumerate((0.0, swing)):
            part = "openhat" if (beat_in_bar == 3 and k == 1 and bar % 2 == 1) else "hat"
            th = t0 + offset * ibi + jit()
            notes.append(Note(th, th + 0.05, 42 if part == "hat" else 46,
                              int(rng.integers(80, 100)) if k == 0 else int(rng.integers(55, 75)), part))
        # bass: root on the beat, sometimes an off-beat passing note
        notes.append(Note(t0 + jit(), t0 + 0.85 * ibi * (swing if rng.random() < 0.4 else 1.0),
                          root + (12 if rng.random() < 0.15 else 0), int(rng.integers(85, 110)), "bass"))
        if rng.random() < 0.35:
            tb = t0 + swing * ibi + jit()
            notes.append(Note(tb, t1 - 0.02, root + int(rng.choice([7, 12, 10, 5])), int(rng.integers(70, 95)),
                              "bass"))
        # chords: on each bar's first beat, held for the bar
        if beat_in_bar == 0 and b + 4 < len(beats):
            chord_root = root + 12
            third = 3 if progression[bar % 4] == 9 else 4
            for interval in (0, third, 7, 12):
                notes.append(Note(t0 + jit() + 0.01 * interval / 12, beats[b + 4] - 0.05, chord_root + interval,
                                  int(rng.integers(50, 70)), "pad"))
    # lead: a phrase in every other two-bar span, on swung eighths
    lead_base = key + 24
    eighths = []
    for b in range(len(beats) - 1):
        eighths += [beats[b], beats[b] + swing * (beats[b + 1] - beats[b])]
    i = 0
    degree = 4
    while i < len(eighths) - 2:
        phrase = (i // 16) % 2 == 0
        if phrase and rng.random() < 0.7:
            length = int(rng.choice([1, 1, 2, 2, 3, 4]))
            end_i = min(i + length, len(eighths) - 1)
            degree = int(np.clip(degree + rng.choice([-2, -1, 1, 2, 0, 3, -3]), 0, 13))
            pitch = lead_base + 12 * (degree // 7) + scale[degree % 7]
            ts = eighths[i] + jit()
            notes.append(Note(ts, eighths[end_i] - 0.03, pitch, int(rng.integers(80, 112)), "lead"))
            i = end_i
        else:
            i += 1
    return [n for n in notes if n.end < duration and n.start >= 0]


def synth_band(sr: int, notes: list[Note], duration: float, rng) -> np.ndarray:
    """Additive-synthesis rendering of a band score: sine-sweep kick, noise snare and hats, harmonic
    bass, soft pad chords, reed-like lead; a short synthetic room and a -70 dBFS noise floor."""
    n = int(duration * sr)
    y = np.zeros(n)
    for note in notes:
        a = int(note.start * sr)
        if a >= n:
            continue
        v = note.velocity / 127
        if note.part == "kick":
            m = min(int(0.35 * sr), n - a)
            t = np.arange(m) / sr
            f = 45 + 110 * np.exp(-t / 0.03)
            seg = np.sin(2 * np.pi * np.cumsum(f) / sr) * np.exp(-t / 0.12) * 0.9
            seg[: int(0.003 * sr)] += rng.standard_normal(int(0.003 * sr))[: m] * 0.3
        elif note.part == "snare":
            m = min(int(0.25 * sr), n - a)
            t = np.arange(m) / sr
            seg = (0.5 * rng.standard_normal(m) * np.exp(-t / 0.06)
                   + 0.4 * np.sin(2 * np.pi * 190 * t) * np.exp(-t / 0.04))
        elif note.part in ("hat", "openhat"):
            m = min(int((0.35 if note.part == "openhat" else 0.06) * sr), n - a)
            t = np.arange(m) / sr
            noise = np.diff(rng.standard_normal(m + 1))  # high-passed noise
            seg = 0.18 * noise * np.exp(-t / (0.12 if note.part == "openhat" else 0.015))
        else:
            b = min(int(note.end * sr), n)
            m = b - a
            if m <= 0:
                continue
            t = np.arange(m) / sr
            f0 = midi_to_hz(note.pitch) * np.ones(m)
            if note.part == "bass":
                seg = 0.5 * harmonic_tone(f0, sr, [1, 0.5, 0.25, 0.1]) * adsr(m, sr, 0.005, 0.2, 0.5, 0.03)
            elif note.part == "pad":
                detuned = harmonic_tone(f0 * 1.003, sr, [1 / h for h in range(1, 9)], rng.random() * 6)
                seg = 0.07 * (harmonic_tone(f0, sr, [1 / h for h in range(1, 9)]) + detuned) * adsr(
                    m, sr, 0.15, 0.3, 0.8, 0.2)
            else:
                cents = 15 * np.sin(2 * np.pi * 5.5 * t) * np.clip(t / 0.3, 0, 1)
                seg = 0.22 * harmonic_tone(f0 * 2 ** (cents / 1200), sr, [1, 0.6, 0.45, 0.3, 0.2, 0.1]) * adsr(
                    m, sr, 0.015, 0.1, 0.75, 0.05)
        y[a:a + m] += v * seg[: n - a]
    # a small room: exponentially decaying noise impulse response, mixed in at -12 dB
    ir_len = int(0.4 * sr)
    ir = rng.standard_normal(ir_len) * np.exp(-np.arange(ir_len) / (0.08 * sr))
    ir /= np.sqrt(np.sum(ir ** 2))
    wet = np.convolve(y, ir)[:n] if n < 200000 else fft_convolve(y, ir)[:n]
    y = y + 0.25 * wet
    y = 0.89 * y / np.max(np.abs(y))
    return y + noise_floor(n, rng, -70.0)


def fft_convolve(x: np.ndarray, h: np.ndarray) -> np.ndarray:
    size = 1 << int(np.ceil(np.log2(len(x) + len(h) - 1)))
    return np.fft.irfft(np.fft.rfft(x, size) * np.fft.rfft(h, size), size)[: len(x) + len(h) - 1]


# ----------------------------------------------------------------------------------------------
# Sampled instruments: FluidSynth with Debian's FluidR3 General MIDI soundfont

SOUNDFONTS = ["/usr/share/sounds/sf2/FluidR3_GM.sf2", "/usr/share/sounds/sf2/default-GM.sf2"]
GM_PROGRAMS = {"lead": 65, "bass": 33, "pad": 4}  # alto sax, fingered electric bass, electric piano
DRUM_KEYS = {"kick": 36, "snare": 38, "hat": 42, "openhat": 46}


def soundfont() -> str | None:
    return next((p for p in SOUNDFONTS if os.path.exists(p)), None)


class FluidSynth:
    """Offline rendering through libfluidsynth's C API (ctypes), sample-accurate: the synth is run up to
    each event's sample before the event is sent."""

    def __init__(self, sr: int, reverb: bool = True):
        name = ctypes.util.find_library("fluidsynth") or "libfluidsynth.so.3"
        lib = ctypes.CDLL(name)
        vp, ci, cd, cs = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_char_p
        for fn, res, args in [
            ("new_fluid_settings", vp, []), ("delete_fluid_settings", None, [vp]),
            ("fluid_settings_setnum", ci, [vp, cs, cd]), ("fluid_settings_setint", ci, [vp, cs, ci]),
            ("new_fluid_synth", vp, [vp]), ("delete_fluid_synth", None, [vp]),
            ("fluid_synth_sfload", ci, [vp, cs, ci]), ("fluid_synth_program_change", ci, [vp, ci, ci]),
            ("fluid_synth_noteon", ci, [vp, ci, ci, ci]), ("fluid_synth_noteoff", ci, [vp, ci, ci]),
            ("fluid_synth_write_float", ci, [vp, ci, vp, ci, ci, vp, ci, ci]),
        ]:
            f = getattr(lib, fn)
            f.restype, f.argtypes = res, args
        self.lib, self.sr = lib, sr
        self.settings = lib.new_fluid_settings()
        lib.fluid_settings_setnum(self.settings, b"synth.sample-rate", float(sr))
        lib.fluid_settings_setnum(self.settings, b"synth.gain", 0.6)
        lib.fluid_settings_setint(self.settings, b"synth.reverb.active", 1 if reverb else 0)
        lib.fluid_settings_setint(self.settings, b"synth.chorus.active", 0)
        self.synth = lib.new_fluid_synth(self.settings)
        path = soundfont()
        if not path or lib.fluid_synth_sfload(self.synth, path.encode(), 1) < 0:
            raise RuntimeError("no General MIDI soundfont")

    def close(self):
        self.lib.delete_fluid_synth(self.synth)
        self.lib.delete_fluid_settings(self.settings)

    def render(self, events: list[tuple[float, int, str, int, int]], duration: float) -> np.ndarray:
        """events: (time, channel, 'on'|'off'|'program', number, velocity); returns mono float64."""
        n = int(duration * self.sr)
        left, right = np.zeros(n, np.float32), np.zeros(n, np.float32)
        pos = 0
        for when, channel, kind, number, velocity in sorted(events, key=lambda e: (e[0], e[2] != "off")):
            target = min(max(int(round(when * self.sr)), pos), n)
            self._write(left, right, pos, target)
            pos = target
            if kind == "program":
                self.lib.fluid_synth_program_change(self.synth, channel, number)
            elif kind == "on":
                self.lib.fluid_synth_noteon(self.synth, channel, number, velocity)
            else:
                self.lib.fluid_synth_noteoff(self.synth, channel, number)
        self._write(left, right, pos, n)
        return 0.5 * (left.astype(np.float64) + right.astype(np.float64))

    def _write(self, left, right, a, b):
        while a < b:
            m = min(b - a, 4096)
            self.lib.fluid_synth_write_float(self.synth, m, left[a:].ctypes.data, 0, 1, right[a:].ctypes.data, 0, 1)
            a += m


def fluidsynth_usable() -> bool:
    try:
        synth = FluidSynth(22050)
        synth.close()
        return True
    except (OSError, RuntimeError, AttributeError):
        return False


def rendered(events, duration: float, sr: int, peak: float, rng) -> np.ndarray:
    """FluidSynth's rendering of `events`, scaled to `peak`, over a -70 dBFS noise floor."""
    synth = FluidSynth(sr)
    try:
        y = synth.render(events, duration)
    finally:
        synth.close()
    return peak * y / max(np.max(np.abs(y)), 1e-9) + noise_floor(len(y), rng, -70.0)


def sampled_band(sr: int, notes: list[Note], duration: float, rng) -> np.ndarray:
    channels = {"lead": 0, "bass": 1, "pad": 2}
    events = [(0.0, ch, "program", GM_PROGRAMS[part], 0) for part, ch in channels.items()]
    for note in notes:
        if note.part in DRUM_KEYS:
            events += [(note.start, 9, "on", DRUM_KEYS[note.part], note.velocity),
                       (note.end, 9, "off", DRUM_KEYS[note.part], 0)]
        else:
            ch = channels[note.part]
            events += [(note.start, ch, "on", note.pitch, note.velocity), (note.end, ch, "off", note.pitch, 0)]
    return rendered(events, duration, sr, 0.89, rng)


def sampled_melody(sr: int, notes: list[Note], duration: float, program: int, rng) -> np.ndarray:
    events = [(0.0, 0, "program", program, 0)]
    for note in notes:
        events += [(note.start, 0, "on", note.pitch, note.velocity), (note.end, 0, "off", note.pitch, 0)]
    return rendered(events, duration, sr, 0.7, rng)


# ----------------------------------------------------------------------------------------------
# (a) MFCC and RMS


def mfcc_matched(y: np.ndarray, feats: Features, n_frames: int) -> np.ndarray:
    """The engine's MFCC recomputed with librosa's mel filter bank and DCT: the signal at the engine's
    analysis rate (analysed_signal), periodic Hann window of 2*hop ending at each frame's instant,
    magnitude spectrum, 40 Slaney mel bands over 0..8000 Hz (area-normalised), log10 floored at
    aubio's 2e-42, orthonormal DCT-II, coefficients 0..15."""
    import librosa

    frames = engine_windows(y, feats, n_frames)
    window = frames.shape[1]
    magnitude = np.abs(np.fft.rfft(frames * librosa.filters.get_window("hann", window, fftbins=True), axis=1))
    sr = feats.analysis_rate  # the mel bands are laid out at the analysis rate
    basis = librosa.filters.mel(sr=sr, n_fft=window, n_mels=MEL_BANDS, fmin=0.0,
                                fmax=min(MEL_MAX_HZ, sr / 2 - 1), htk=False, norm="slaney", dtype=np.float64)
    log_mel = np.log10(np.maximum(magnitude @ basis.T, AUBIO_LOG_FLOOR))
    return librosa.feature.mfcc(S=log_mel.T, n_mfcc=MFCC_COUNT, dct_type=2, norm="ortho").T


def mfcc_standard(y: np.ndarray, feats: Features, n_frames: int) -> tuple[np.ndarray, int]:
    """librosa's usual MFCC at the engine's frame rate and window length: power mel spectrogram,
    power_to_db (top_db=80), centred frames. Returns (frames x 16 aligned to the engine's frames,
    the frame shift applied)."""
    import librosa

    sr, window = feats.sr, feats.window
    hop = sr // feats.fps
    m = librosa.feature.mfcc(y=y.astype(np.float32), sr=sr, n_mfcc=MFCC_COUNT, n_fft=window, hop_length=hop,
                             n_mels=MEL_BANDS, fmin=0.0, fmax=min(MEL_MAX_HZ, sr / 2 - 1)).T
    # librosa frame j is centred on sample j*hop; the engine's frame k on ceil(k*sr/fps) - window/2.
    shift = int(round(window / 2 / hop))
    return align(m, shift, n_frames), shift


def align(reference: np.ndarray, shift: int, n_frames: int) -> np.ndarray:
    """reference[k - shift] for k < n_frames, NaN where it does not exist."""
    out = np.full((n_frames,) + reference.shape[1:], np.nan)
    for k in range(max(shift, 0), n_frames):
        if 0 <= k - shift < len(reference):
            out[k] = reference[k - shift]
    return out


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    if len(a) < 3 or np.std(a) == 0 or np.std(b) == 0:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


def compare_mfcc_rms(piece: Piece, feats: Features) -> dict:
    import librosa

    sr, fps, y = piece.sr, feats.fps, piece.y
    n = len(feats.values)
    window = feats.window
    first = int(np.ceil(window * fps / sr))  # frames before this one still hold the zeros before the start
    engine = feats.mfcc().astype(np.float64)
    matched = mfcc_matched(y, feats, n)
    standard, shift = mfcc_standard(y, feats, n)
    keep = slice(first, n - shift)
    res = {
        "piece": piece.name, "frames": n - first - shift,
        "matched_corr": [pearson(engine[keep, i], matched[keep, i]) for i in range(MFCC_COUNT)],
        "matched_max_abs_diff": [float(np.max(np.abs(engine[keep, i] - matched[keep, i]))) for i in range(MFCC_COUNT)],
        "matched_scale": [float(np.std(engine[keep, i])) for i in range(MFCC_COUNT)],
        "standard_corr": [pearson(engine[keep, i], standard[keep, i]) for i in range(MFCC_COUNT)],
        # slope of engine ~ librosa: 1/20 if the only difference were 20*log10 vs log10 of a magnitude
        "standard_slope": [float(np.polyfit(standard[keep, i], engine[keep, i], 1)[0]) for i in range(MFCC_COUNT)],
        "standard_shift_frames": shift,
    }
    # RMS: the engine's is over the unwindowed 2*hop samples of the analysed signal ending at the
    # frame instant; librosa is given exactly those windows, laid end to end.
    frames = engine_windows(y, feats, n)
    rms_engine = feats["rms"].astype(np.float64)
    rms_librosa = librosa.feature.rms(y=frames.ravel().astype(np.float32), frame_length=frames.shape[1],
                                      hop_length=frames.shape[1], center=False)[0][:n]
    std_rms = librosa.feature.rms(y=y.astype(np.float32), frame_length=window, hop_length=sr // fps)[0]
    std_rms = align(std_rms[:, None], shift, n)[:, 0]
    rel = np.abs(rms_engine - rms_librosa) / np.maximum(rms_librosa, 1e-4)
    res.update({
        "rms_corr_librosa_same_frames": pearson(rms_engine[keep], rms_librosa[keep]),
        "rms_max_rel_diff_librosa_same_frames": float(np.nanmax(rel[keep])),
        "rms_corr_librosa_centred": pearson(rms_engine[keep], std_rms[keep]),
        "loudness_max_abs_diff_db": float(np.max(np.abs(
            feats["loudness"][keep] - np.maximum(-100, 20 * np.log10(np.maximum(rms_engine[keep], 1e-5)))))),
    })
    return res


# ----------------------------------------------------------------------------------------------
# (b) pitch


PYIN_FRAME_HOPS = 4  # pyin's window: 4 hops (2048 samples at 44.1/48 kHz), two periods of 43 Hz


def pyin_reference(y: np.ndarray, sr: int, hop: int, fmin=65.4, fmax=2093.0):
    """librosa.pyin on the engine's hop grid (`hop` samples; frame j centred on sample j*hop):
    (midi, voiced)."""
    import librosa

    f0, voiced, _ = librosa.pyin(y.astype(np.float32), fmin=fmin, fmax=fmax, sr=sr,
                                 frame_length=PYIN_FRAME_HOPS * hop, hop_length=hop, center=True)
    midi = librosa.hz_to_midi(f0)
    return midi, voiced & np.isfinite(midi)


def at_engine_frames(ref: np.ndarray, ref_voiced: np.ndarray, sr: int, fps: int, hop: int, n_frames: int,
                     lag_hops: int):
    """The pyin frames the engine's frames describe: frame k's pitch comes from aubio's window ending at
    the last hop boundary before its instant (`hop` samples apart); the pyin frame centred `lag_hops`
    hops before that boundary. Returns (midi, voiced, centre time) per engine frame."""
    last_hop = frame_ends(n_frames, sr, fps) // hop  # hops completed before frame k
    j = last_hop - lag_hops
    ok = (j >= 0) & (j < len(ref))
    midi = np.full(n_frames, np.nan)
    vflag = np.zeros(n_frames, bool)
    midi[ok] = ref[j[ok]]
    vflag[ok] = ref_voiced[j[ok]]
    return midi, vflag & np.isfinite(midi), (last_hop - lag_hops) * hop / sr


def truth_at(notes: list[Note], times: np.ndarray, margin: float) -> np.ndarray:
    """The MIDI note sounding at each time, NaN within `margin` s of a note's ends or between notes."""
    out = np.full(len(times), np.nan)
    for note in notes:
        inside = (times >= note.start + margin) & (times <= note.end - margin)
        out[inside] = note.pitch
    return out


def compare_pitch(piece: Piece, feats: Features) -> dict:
    sr, fps = piece.sr, feats.fps
    n = len(feats.values)
    pitch = feats["pitch"].astype(np.float64)
    voiced = feats["voiced"] > 0.5
    # The engine's pitch window is not in the schema, and YIN's difference function leans on the early
    # part of its window: line pyin up at the lag (0..3 hops) where the two agree best.
    full_ref, full_voiced = pyin_reference(piece.y, sr, feats.hop)

    def lined_up(lag):
        r, v, c = at_engine_frames(full_ref, full_voiced, sr, fps, feats.hop, n, lag)
        b = voiced & v
        return (np.mean(np.abs(pitch[b] - r[b]) > 0.5) if b.any() else 1.0), lag, r, v, c

    _, lag, ref, ref_voiced, centre = min((lined_up(lag) for lag in range(4)), key=lambda t: t[0])
    both = voiced & ref_voiced
    diff = pitch - ref
    gross = np.abs(diff) > 0.5
    octave = gross & (np.abs(diff - 12 * np.round(diff / 12)) <= 0.5)
    truth = truth_at(piece.notes, centre, margin=feats.window / sr)
    on_note = np.isfinite(truth)
    eng_truth = voiced & on_note
    ref_truth = ref_voiced & on_note
    return {
        "piece": piece.name, "frames": int(n), "lag_hops": int(lag),
        "both_voiced": int(both.sum()),
        "gross_error_rate_vs_pyin": float(gross[both].mean()) if both.any() else float("nan"),
        "octave_error_rate_vs_pyin": float(octave[both].mean()) if both.any() else float("nan"),
        "median_abs_diff_semitones": float(np.median(np.abs(diff[both]))) if both.any() else float("nan"),
        "voicing_agreement": float(np.mean(voiced == ref_voiced)),
        "engine_voiced_fraction": float(voiced.mean()), "pyin_voiced_fraction": float(ref_voiced.mean()),
        "engine_recall_on_notes": float(voiced[on_note].mean()) if on_note.any() else float("nan"),
        "pyin_recall_on_notes": float(ref_voiced[on_note].mean()) if on_note.any() else float("nan"),
        "engine_gross_error_vs_notes": float((np.abs(pitch - truth)[eng_truth] > 0.5).mean())
        if eng_truth.any() else float("nan"),
        "pyin_gross_error_vs_notes": float((np.abs(ref - truth)[ref_truth] > 0.5).mean())
        if ref_truth.any() else float("nan"),
    }


# ----------------------------------------------------------------------------------------------
# (c) tempo and beats


def engine_beats(feats: Features) -> tuple[np.ndarray, np.ndarray]:
    """(times of frames flagged as beats, the beat instants they imply: frame time minus
    beat_phase * beat period, which undoes the frame's lag behind the beat)."""
    k = np.nonzero(feats["beat"] > 0.5)[0]
    t = feats.times[k]
    tempo = feats["tempo"][k].astype(np.float64)
    implied = t - np.where(tempo > 0, feats["beat_phase"][k] * 60.0 / np.maximum(tempo, 1e-6), 0.0)
    return t, implied


def beat_scores(reference: np.ndarray, estimate: np.ndarray) -> dict:
    import mir_eval

    ref = mir_eval.beat.trim_beats(np.asarray(reference, dtype=float))
    est = mir_eval.beat.trim_beats(np.sort(np.asarray(estimate, dtype=float)))
    if len(est) == 0:
        return {"f_measure": 0.0, "cmlt": 0.0, "amlt": 0.0}
    _, _, cmlt, amlt = mir_eval.beat.continuity(ref, est)
    return {"f_measure": float(mir_eval.beat.f_measure(ref, est)), "cmlt": float(cmlt), "amlt": float(amlt)}


def compare_beats(piece: Piece, feats: Features, with_librosa: bool = True) -> dict:
    import librosa

    flags, implied = engine_beats(feats)
    t = feats.times
    tempo = feats["tempo"].astype(np.float64)
    settled = t >= 8.0
    ann = piece.beats
    # the annotated tempo around each frame, from the local inter-beat interval
    ibi = np.diff(ann)
    local = np.interp(t, ann[:-1] + ibi / 2, 60.0 / ibi)
    rel = np.abs(tempo[settled] - local[settled]) / local[settled]
    nearest = np.array([f - ann[np.argmin(np.abs(ann - f))] for f in flags]) if len(flags) else np.array([])
    res = {
        "piece": piece.name,
        "annotated_tempo": float(piece.tempo) if piece.tempo else float(np.median(60 / ibi)),
        "engine_tempo_median": float(np.median(tempo[settled])),
        "engine_tempo_median_rel_error": float(np.median(rel)),
        "engine_tempo_octave_ok_fraction": float(np.mean(
            np.min([np.abs(tempo[settled] / local[settled] - r) for r in (0.5, 1, 2)], axis=0) < 0.04)),
        "engine_beats": int(len(flags)), "annotated_beats": int(len(ann)),
        "engine_flag": beat_scores(ann, flags),
        "engine_implied": beat_scores(ann, implied),
        "flag_median_offset_ms": float(1000 * np.median(nearest)) if len(nearest) else float("nan"),
    }
    if with_librosa:
        y = piece.y.astype(np.float32)
        lib_tempo, lib_beats = librosa.beat.beat_track(y=y, sr=piece.sr, hop_length=512, units="time")
        res["librosa_tempo"] = float(np.atleast_1d(lib_tempo)[0])
        res["librosa"] = beat_scores(ann, lib_beats)
    return res


# ----------------------------------------------------------------------------------------------
# The suite


def make_material(quick: bool, sampled: bool):
    """(mfcc pieces, pitch pieces, beat pieces)."""
    sr = 44100
    rng = np.random.default_rng(20240607)
    mfcc_pieces, pitch_pieces, beat_pieces = [], [], []

    dur = 12.0 if quick else 30.0
    notes = random_melody(rng, dur)
    melody = Piece("melody (synth reed)", sr, synth_melody(sr, notes, rng, dur, "reed"), notes,
                   description="random stepwise major-scale melody, 10-harmonic reed timbre, 25-cent vibrato")
    pitch_pieces.append(melody)
    mfcc_pieces.append(melody)
    if not quick:
        for timbre, low, high in (("flute", 67, 91), ("string", 43, 72), ("voice", 52, 76)):
            d = 20.0
            nn = random_melody(rng, d, low, high)
            pitch_pieces.append(Piece(f"melody (synth {timbre})", sr, synth_melody(sr, nn, rng, d, timbre), nn))

    clicks, beats = click_track(sr, 120.0, 20.0 if quick else 30.0, rng)
    beat_pieces.append(Piece("clicks 120 BPM", sr, clicks, beats=beats, tempo=120.0,
                             description="50 ms clicks over a -60 dBFS noise floor"))
    if not quick:
        for bpm in (60.0, 90.0, 100.0, 128.0, 140.0, 174.0):
            y, b = click_track(sr, bpm, 30.0, rng)
            beat_pieces.append(Piece(f"clicks {bpm:g} BPM", sr, y, beats=b, tempo=bpm))
        y, b = click_track(sr, 120.0, 30.0, rng, noise_db=None)
        beat_pieces.append(Piece("clicks 120 BPM, digital silence", sr, y, beats=b, tempo=120.0,
                                 description="the same clicks with exact zeros between them"))

    # The band: quick runs take 20 s with a gentle drift; full runs 60 s with a strong one, and the two
    # variants that tell swing and drift apart.
    dur = 20.0 if quick else 60.0
    drift = 0.02 if quick else 0.04
    band_beats = tempo_curve_beats(dur, 112.0, drift, 40.0)
    score = band_score(band_beats, rng, duration=dur)
    band = Piece(f"band (synth, swing, drift {drift:.0%})", sr, synth_band(sr, score, dur, rng), score, band_beats,
                 description=f"drums/bass/chords/lead, swing 0.62, tempo 112 BPM +-{drift:.0%} over 40 s (sine), "
                             "8 ms timing jitter, small synthetic room, -70 dBFS noise floor")
    beat_pieces.append(band)
    mfcc_pieces.append(band)
    if not quick:
        for label, swing, d in (("straight, drift 4%", 0.5, 0.04), ("swing, steady", 0.62, 0.0)):
            b = tempo_curve_beats(dur, 112.0, d, 40.0)
            sc = band_score(b, rng, swing=swing, duration=dur)
            beat_pieces.append(Piece(f"band (synth, {label})", sr, synth_band(sr, sc, dur, rng), sc, b))

    if sampled:
        if not quick:
            steady = tempo_curve_beats(60.0, 96.0, 0.0, 40.0)
            s2 = band_score(steady, rng, swing=0.5, jitter=0.006, duration=60.0)
            beat_pieces.append(Piece("band (FluidR3 sampled, straight 96 BPM)", sr, sampled_band(sr, s2, 60.0, rng),
                                     s2, steady, tempo=96.0))
        y = sampled_band(sr, score, dur, rng)
        piece = Piece(f"band (FluidR3 sampled, swing, drift {drift:.0%})", sr, y, score, band_beats,
                      description="the band score played by FluidSynth with FluidR3 GM samples and reverb")
        beat_pieces.append(piece)
        mfcc_pieces.append(piece)
        programs = [("alto sax", 65, 55, 80)] if quick else [
            ("alto sax", 65, 55, 80), ("flute", 73, 67, 91), ("violin", 40, 57, 86), ("cello", 42, 38, 64),
            ("trumpet", 56, 55, 80), ("piano", 0, 45, 84)]
        for name, program, low, high in programs:
            d = 12.0 if quick else 20.0
            nn = random_melody(rng, d, low, high)
            pitch_pieces.append(Piece(f"melody (FluidR3 {name})", sr, sampled_melody(sr, nn, d, program, rng), nn))
    if not quick:
        mfcc_pieces.append(Piece("pink noise bursts", sr, pink_bursts(sr, 10.0, rng)))
    return mfcc_pieces, pitch_pieces, beat_pieces


def traumerei(work: Path) -> Piece:
    """The demo's Träumerei as the build plays it (FluidR3's sampled piano, build/tools/cadenza-render), with
    rubato: ritardandi at the phrase ends and two fermatas. Its beats are annotated by its own score:
    every quarter note, timed by the tempo map tools/score_to_midi.py writes into the MIDI file."""
    import importlib.util
    import librosa

    tools = Path(__file__).resolve().parent.parent / "tools"
    spec = importlib.util.spec_from_file_location("score_to_midi", tools / "score_to_midi.py")
    score_to_midi = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(score_to_midi)
    score = score_to_midi.parse_score(score_to_midi.DEFAULT_SCORE.read_text())
    _, occurrences = score_to_midi.performance(score)
    changes = score_to_midi.tempo_changes(score, occurrences)
    quarters = int(sum(score.bar_beats(bar) for bar, _ in occurrences))
    beats = np.array([score_to_midi.seconds_at(changes, Fraction(k)) for k in range(quarters)])
    wav = work / "traumerei_rendered.wav"
    subprocess.run([str(tools.parent / "build" / "tools" / "cadenza-render"), str(score_to_midi.DEFAULT_OUT),
                    "--out", str(wav), "--quiet"], check=True)
    y, sr = librosa.load(wav, sr=None, mono=True)
    return Piece("Träumerei (FluidR3 piano, rubato)", sr, y, beats=beats,
                 description="the demo's piece rendered by the build's cadenza-render; beats from its score's tempo map "
                             "(♩ = 72 with ritardandi and fermatas)")


def pink_bursts(sr: int, duration: float, rng) -> np.ndarray:
    n = int(duration * sr)
    white = np.fft.rfft(rng.standard_normal(n))
    f = np.maximum(np.fft.rfftfreq(n, 1 / sr), 1.0)
    pink = np.fft.irfft(white / np.sqrt(f), n)
    gate = np.repeat(rng.uniform(0.05, 1.0, int(duration * 4) + 1), sr // 4)[:n]
    y = pink * gate
    return 0.5 * y / np.max(np.abs(y)) + noise_floor(n, rng, -70)


def run_suite(cli: Path, work: Path, quick: bool = False, sampled: bool | None = None, log=print) -> dict:
    import librosa

    work.mkdir(parents=True, exist_ok=True)
    if sampled is None:
        sampled = fluidsynth_usable()
    started = time.time()
    mfcc_pieces, pitch_pieces, beat_pieces = make_material(quick, sampled)
    if sampled and not quick:
        beat_pieces.append(traumerei(work))
    cache: dict[str, Features] = {}

    def features_of(piece: Piece) -> Features:
        if piece.name not in cache:
            wav = work / (piece.name.replace(" ", "_").replace(",", "").replace("(", "").replace(")", "") + ".wav")
            piece.y = write_wav(wav, piece.y, piece.sr)  # compare on the samples as the file holds them
            cache[piece.name] = engine_features(cli, wav)
        return cache[piece.name]

    results = {"cli": str(cli), "quick": quick, "sampled_instruments": sampled,
               "librosa": librosa.__version__, "numpy": np.__version__,
               "mfcc_differences": MFCC_DIFFERENCES, "mfcc": [], "pitch": [], "beats": []}
    for piece in mfcc_pieces:
        log(f"  mfcc/rms: {piece.name}")
        results["mfcc"].append(compare_mfcc_rms(piece, features_of(piece)))
    for piece in pitch_pieces:
        log(f"  pitch: {piece.name}")
        results["pitch"].append(compare_pitch(piece, features_of(piece)))
    for piece in beat_pieces:
        log(f"  beats: {piece.name}")
        results["beats"].append(compare_beats(piece, features_of(piece)))
    results["seconds"] = time.time() - started
    results["material"] = {p.name: p.description for p in mfcc_pieces + pitch_pieces + beat_pieces if p.description}
    return results


# ----------------------------------------------------------------------------------------------
# Reports


def fmt(x, digits=3):
    return "nan" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def report_lines(r: dict) -> list[str]:
    lines = ["# Cadenza feature engine validation", "",
             f"CLI: `{r['cli']}`; librosa {r['librosa']}; {'quick' if r['quick'] else 'full'} run; "
             f"sampled instruments (FluidSynth + FluidR3 GM): {'yes' if r['sampled_instruments'] else 'no'}; "
             f"{r['seconds']:.0f} s.", "",
             "No annotated real recording was reachable (none ships in the PyPI/Debian packages inspected); "
             "all material is synthesised here, some of it with sampled real instruments.", ""]
    lines += ["## (a) MFCC per coefficient: Pearson correlation with librosa", "",
              "`matched` = librosa filter bank + DCT on the engine's own framing (magnitude, log10); "
              "`standard` = librosa.feature.mfcc defaults (power, dB, top_db 80, centred), same n_fft.", ""]
    header = "| piece | kind | " + " | ".join(f"c{i}" for i in range(MFCC_COUNT)) + " |"
    lines += [header, "|" + "---|" * (MFCC_COUNT + 2)]
    for m in r["mfcc"]:
        lines.append(f"| {m['piece']} | matched | " + " | ".join(fmt(c, 4) for c in m["matched_corr"]) + " |")
        lines.append("| | standard | " + " | ".join(fmt(c, 3) for c in m["standard_corr"]) + " |")
        lines.append("| | matched max abs diff | " + " | ".join(f"{c:.1e}" for c in m["matched_max_abs_diff"]) + " |")
    lines += ["", "| piece | RMS corr (same frames) | RMS max rel diff | RMS corr (librosa centred) | "
                  "loudness vs 20log10(rms), max dB |", "|---|---|---|---|---|"]
    for m in r["mfcc"]:
        lines.append(f"| {m['piece']} | {fmt(m['rms_corr_librosa_same_frames'], 6)} | "
                     f"{m['rms_max_rel_diff_librosa_same_frames']:.1e} | {fmt(m['rms_corr_librosa_centred'], 4)} | "
                     f"{m['loudness_max_abs_diff_db']:.1e} |")
    lines += ["", "Documented differences between the engine's MFCC and librosa's standard one:", ""]
    lines += [f"- {d}" for d in r["mfcc_differences"]]
    lines += ["", "## (b) Pitch against librosa.pyin", "",
              "| piece | lag (hops) | both voiced | gross err (>0.5 st) | octave err | median abs diff (st) | voicing agreement | "
              "engine voiced | pyin voiced | engine gross vs notes | pyin gross vs notes |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in r["pitch"]:
        lines.append(f"| {p['piece']} | {p['lag_hops']} | {p['both_voiced']} | {fmt(p['gross_error_rate_vs_pyin'])} | "
                     f"{fmt(p['octave_error_rate_vs_pyin'])} | {fmt(p['median_abs_diff_semitones'])} | "
                     f"{fmt(p['voicing_agreement'])} | {fmt(p['engine_voiced_fraction'])} | "
                     f"{fmt(p['pyin_voiced_fraction'])} | {fmt(p['engine_gross_error_vs_notes'])} | "
                     f"{fmt(p['pyin_gross_error_vs_notes'])} |")
    lines += ["", "## (c) Tempo and beats (mir_eval, beats before 5 s trimmed, +-70 ms window)", "",
              "`flag` = times of frames with beat = 1 (what a live consumer sees); `implied` = frame time minus "
              "beat_phase x period.", "",
              "| piece | tempo ann. | engine tempo (median, >8 s) | rel. error | F flag | F implied | CMLt | AMLt | "
              "beats found/ann. | flag offset ms | librosa tempo | librosa F |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for b in r["beats"]:
        lines.append(f"| {b['piece']} | {fmt(b['annotated_tempo'], 1)} | {fmt(b['engine_tempo_median'], 2)} | "
                     f"{100 * b['engine_tempo_median_rel_error']:.2f}% | {fmt(b['engine_flag']['f_measure'])} | "
                     f"{fmt(b['engine_implied']['f_measure'])} | {fmt(b['engine_flag']['cmlt'])} | "
                     f"{fmt(b['engine_flag']['amlt'])} | {b['engine_beats']}/{b['annotated_beats']} | "
                     f"{fmt(b['flag_median_offset_ms'], 1)} | {fmt(b.get('librosa_tempo'), 1)} | "
                     f"{fmt(b.get('librosa', {}).get('f_measure'))} |")
    if r.get("material"):
        lines += ["", "## Material", ""] + [f"- {k}: {v}" for k, v in r["material"].items()]
    return lines


def print_table(r: dict, out=sys.stdout):
    w = out.write
    w("\n(a) MFCC: Pearson correlation per coefficient (matched = engine framing; standard = librosa defaults)\n")
    w(f"{'piece':42s} {'kind':8s} " + " ".join(f"{'c' + str(i):>6s}" for i in range(MFCC_COUNT)) + "\n")
    for m in r["mfcc"]:
        w(f"{m['piece'][:42]:42s} {'matched':8s} " + " ".join(f"{c:6.4f}" for c in m["matched_corr"]) + "\n")
        w(f"{'':42s} {'standard':8s} " + " ".join(f"{c:6.3f}" for c in m["standard_corr"]) + "\n")
        w(f"{'':42s} {'maxdiff':8s} " + " ".join(f"{c:6.0e}" for c in m["matched_max_abs_diff"]) + "\n")
    w(f"\n{'piece':42s} {'RMS corr':>9s} {'max rel':>8s} {'corr ctr':>9s}\n")
    for m in r["mfcc"]:
        w(f"{m['piece'][:42]:42s} {m['rms_corr_librosa_same_frames']:9.6f} "
          f"{m['rms_max_rel_diff_librosa_same_frames']:8.1e} {m['rms_corr_librosa_centred']:9.4f}\n")
    w("\n(b) pitch vs librosa.pyin (gross = |diff| > 0.5 semitone on frames both call voiced)\n")
    w(f"{'piece':34s} {'both':>6s} {'gross':>7s} {'octave':>7s} {'med':>6s} {'vc.agr':>7s} {'eng.v':>6s} "
      f"{'pyin.v':>6s} {'eng~nt':>7s} {'pyin~nt':>7s}\n")
    for p in r["pitch"]:
        w(f"{p['piece'][:34]:34s} {p['both_voiced']:6d} {fmt(p['gross_error_rate_vs_pyin']):>7s} "
          f"{fmt(p['octave_error_rate_vs_pyin']):>7s} {fmt(p['median_abs_diff_semitones']):>6s} "
          f"{fmt(p['voicing_agreement']):>7s} {fmt(p['engine_voiced_fraction']):>6s} "
          f"{fmt(p['pyin_voiced_fraction']):>6s} {fmt(p['engine_gross_error_vs_notes']):>7s} "
          f"{fmt(p['pyin_gross_error_vs_notes']):>7s}\n")
    w("\n(c) tempo and beats (mir_eval F-measure, +-70 ms; flag = beat frames, implied = minus phase)\n")
    w(f"{'piece':40s} {'ann':>6s} {'engine':>7s} {'err%':>6s} {'F flag':>7s} {'F impl':>7s} {'CMLt':>6s} "
      f"{'AMLt':>6s} {'found':>9s} {'off ms':>7s} {'lib bpm':>7s} {'lib F':>6s}\n")
    for b in r["beats"]:
        w(f"{b['piece'][:40]:40s} {b['annotated_tempo']:6.1f} {b['engine_tempo_median']:7.2f} "
          f"{100 * b['engine_tempo_median_rel_error']:6.2f} {b['engine_flag']['f_measure']:7.3f} "
          f"{b['engine_implied']['f_measure']:7.3f} {b['engine_flag']['cmlt']:6.3f} {b['engine_flag']['amlt']:6.3f} "
          f"{b['engine_beats']:4d}/{b['annotated_beats']:<4d} {fmt(b['flag_median_offset_ms'], 1):>7s} "
          f"{fmt(b.get('librosa_tempo'), 1):>7s} {fmt(b.get('librosa', {}).get('f_measure')):>6s}\n")
    w("\nNo annotated real recording was reachable; all material is synthesised (see the report).\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "build" / "validation", help="report folder")
    parser.add_argument("--cli", type=Path, default=None, help="cadenza-cli to check (default: the newer build)")
    parser.add_argument("--quick", action="store_true", help="the short synthetic part only (what the test runs)")
    parser.add_argument("--no-sampled", action="store_true", help="skip FluidSynth-rendered material")
    args = parser.parse_args(argv)
    cli = args.cli or default_cli()
    if not cli.exists():
        print(f"validate_features: no CLI at {cli}; build it with tools/cadenza build", file=sys.stderr)
        return 1
    out = args.out if args.out.is_absolute() else Path.cwd() / args.out
    print(f"validate_features: checking {cli} (reports in {out})")
    results = run_suite(cli, out / "audio", quick=args.quick, sampled=False if args.no_sampled else None)
    print_table(results)
    out.mkdir(parents=True, exist_ok=True)
    (out / "validation.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "validation.md").write_text("\n".join(report_lines(results)) + "\n")
    print(f"\nwrote {out / 'validation.json'} and {out / 'validation.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
