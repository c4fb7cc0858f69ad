"""The node's motion follows the player, not the volume knob, and its learned half moves on every
input: the real node in Godot (tools/node_motion.gd) on the evaluation set's nocturne, measured by
training.coupling."""

import mido
import numpy as np

from training.coupling import coupling, midi_onsets, node_motion
from training.coupling_table import quieter
from training.engine_features import render_midi
from training.performances import PIECES
from training.performances import write_midi as write_performance

FPS = 30
# The nocturne's first two phrases: a melody over triplets at 60 BPM with rubato and a phrase's
# swell, about 33 s.
EXCERPT_BEATS = 32
QUIET_DB = -25.0
# What "moves alike" means: mean joint speed within 20 %, beat alignment and both correlations
# within 0.1.
SPEED_TOLERANCE, FIGURE_TOLERANCE = 0.2, 0.1
# Absolute dynamics, the behaviour these tests guard against, moves far less at -25 dB, and clearly
# less at half the velocity (-12 dB on the General MIDI curve).
ABSOLUTE_SHARE_QUIETER, ABSOLUTE_SHARE_SOFTER = 0.5, 0.7
# The learned half on MIDI: the mean joint distance from the procedural gestures alone, and that
# distance less its own mean over the performance (what a constant offset lacks), in metres.
# Measured: 2.0 and 2.1 mm; a model that hears nothing on MIDI (the MFCC one): 0.08 and 0.12 mm.
LEARNED_MEAN_METRES, LEARNED_VARYING_METRES = 0.001, 0.001


def nocturne(tmp_path, velocity_scale=1.0):
    piece = PIECES["nocturne"]()
    piece.notes = [note for note in piece.notes if note.beat < EXCERPT_BEATS]
    midi = tmp_path / "nocturne.mid"
    write_performance(piece, midi)
    if velocity_scale != 1.0:
        song = mido.MidiFile(midi)
        for track in song.tracks:
            for i, message in enumerate(track):
                if message.type == "note_on" and message.velocity > 0:
                    track[i] = message.copy(velocity=max(1, round(message.velocity * velocity_scale)))
        midi = tmp_path / "nocturne-softer.mid"
        song.save(midi)
    return midi


def assert_alike(loud, soft, onsets, what):
    a, b = coupling(loud, FPS, *onsets), coupling(soft, FPS, *onsets)
    figures = {k: (round(a[k], 3), round(b[k], 3)) for k in ("mean_speed", "ba", "z", "r_speed_density", "r_speed_velocity")}
    assert abs(b["mean_speed"] / a["mean_speed"] - 1.0) < SPEED_TOLERANCE, (what, figures)
    for figure in ("ba", "r_speed_density", "r_speed_velocity"):
        assert abs(a[figure] - b[figure]) <= FIGURE_TOLERANCE, (what, figure, figures)
    assert min(a["z"], b["z"]) >= 3.0, (what, figures)
    return a, b


def test_the_same_audio_25_db_lower_moves_alike_and_absolute_dynamics_does_not(tmp_path):
    midi = nocturne(tmp_path)
    onsets = midi_onsets(midi)
    render_midi(midi, tmp_path / "nocturne.wav")
    music = {"as rendered": tmp_path / "nocturne.wav", "quieter": quieter(tmp_path / "nocturne.wav", tmp_path / "q.wav", QUIET_DB)}
    relative = {level: node_motion(path, FPS) for level, path in music.items()}
    assert_alike(relative["as rendered"], relative["quieter"], onsets, "relative")
    absolute = {level: node_motion(path, FPS, dynamics="absolute") for level, path in music.items()}
    speeds = {level: coupling(m, FPS, *onsets)["mean_speed"] for level, m in absolute.items()}
    assert speeds["quieter"] < ABSOLUTE_SHARE_QUIETER * speeds["as rendered"], speeds


def test_half_the_velocity_moves_alike_and_absolute_dynamics_does_not(tmp_path):
    midi, softer = nocturne(tmp_path), nocturne(tmp_path, 0.5)
    onsets = midi_onsets(midi)
    for path in ("file", "live"):
        assert_alike(node_motion(midi, FPS, path=path), node_motion(softer, FPS, path=path), onsets, path)
    speeds = [coupling(node_motion(m, FPS, dynamics="absolute"), FPS, *onsets)["mean_speed"] for m in (midi, softer)]
    assert speeds[1] < ABSOLUTE_SHARE_SOFTER * speeds[0], speeds


def test_the_shipped_model_moves_on_a_midi_file_and_played_live_with_the_music(tmp_path):
    # The shipped model hears what the symbolic analysis gives (models/README.md): on MIDI its
    # learned half changes the joints, and by an amount that changes with the music, which a
    # constant offset (a model that hears nothing and holds a pose) does not.
    midi = nocturne(tmp_path)
    for path in ("file", "live"):
        shipped, procedural = node_motion(midi, FPS, path=path), node_motion(midi, FPS, model="none", path=path)
        difference = shipped - procedural
        mean = np.linalg.norm(difference, axis=-1).mean()
        varying = np.linalg.norm(difference - difference.mean(axis=0), axis=-1).mean()
        assert mean > LEARNED_MEAN_METRES and varying > LEARNED_VARYING_METRES, (path, mean, varying)
