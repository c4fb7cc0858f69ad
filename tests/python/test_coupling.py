"""training.coupling on motion whose relation to the notes is known: a nod whose still points fall
on the notes, the same nod half a beat late, motion that ignores the notes, motion whose speed
follows the note density, a pose that stops; and the notes of a MIDI file through the engine."""


import mido
import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d

from training.coupling import alignment, beat_alignment, coupling, main, merge_onsets, midi_onsets, node_motion
from training.motion import frame_speed
from training.engine_features import default_cli, render_midi
from training.performances import PIECES
from training.performances import write_midi as write_performance
from training.skeleton import JOINT_TABLE, rest_positions
from training.validate_features import click_track, write_wav

FPS = 30.0


def nodding(times, fps=FPS, amplitude=0.05, period=1.0):
    """The rest pose with the head joints swinging along z as cos(2 pi t / period): the speed is 0
    (a kinematic beat) every half period from t = 0."""
    t = np.asarray(times)
    positions = np.repeat(rest_positions().reshape(1, 14, 3), len(t), axis=0).astype(float)
    positions[:, 4:6, 2] += amplitude * np.cos(2 * np.pi * t / period)[:, None]
    return positions


def beats_120(seconds):
    return np.arange(0.0, seconds, 0.5)


def test_merged_onsets_make_a_chord_one_event_with_its_loudest_velocity():
    times, velocities = merge_onsets([0.0, 0.02, 0.049, 0.2, 0.26], [0.3, 0.9, 0.5, 0.4, 0.6])
    assert times.tolist() == [0.0, 0.2, 0.26]
    assert velocities.tolist() == [0.9, 0.4, 0.6]


def test_alignment_scores_distance_in_frames():
    assert alignment([10, 20], [10, 20]) == pytest.approx(1.0)
    assert alignment([13], [10, 40]) == pytest.approx(np.exp(-9 / 18))  # 3 frames: exp(-1/2)
    assert alignment([], [1]) == 0.0


def test_a_nod_still_on_every_beat_is_far_above_random_and_half_a_beat_late_is_below():
    seconds = 30
    t = np.arange(int(seconds * FPS)) / FPS
    beats = beats_120(seconds)
    on_beat = coupling(nodding(t), FPS, beats, np.full(len(beats), 0.7))
    late = coupling(nodding(t - 0.25), FPS, beats, np.full(len(beats), 0.7))
    assert on_beat["ba"] > 0.9 and on_beat["z"] > 5, on_beat
    assert late["ba"] < on_beat["random_mean"] and late["z"] < -3, late
    assert on_beat["frozen_share"] == 0.0


def test_z_does_not_hang_on_which_random_frames_were_drawn():
    # Running sixteenths at 132 BPM (random frames score 0.9 on notes this dense) and a rock that
    # is still on every second one, under motion that ignores them: z near the targets' 3, where
    # the estimate of the random frames' spread decides a row. With 20 draws z ran from 2.6 to 3.5
    # by the seed; with 1000, 2.56 to 2.66.
    sixteenth = 60.0 / 132.0 / 4.0
    seconds = 45
    t = np.arange(int(seconds * FPS)) / FPS
    rock = frame_speed(nodding(t, period=4 * sixteenth), FPS)
    speed = rock + np.random.default_rng(5).uniform(0.0, 2.0 * rock.max(), len(rock))
    notes = np.arange(0.0, seconds, sixteenth) * FPS
    zs = [beat_alignment(speed, notes, seed=seed)["z"] for seed in range(5)]
    assert 1.5 < np.mean(zs) < 4.0, zs
    assert max(zs) - min(zs) < 0.2, zs


def test_motion_that_ignores_the_music_is_not_called_aligned():
    rng = np.random.default_rng(7)
    frames = int(60 * FPS)
    wander = np.cumsum(rng.normal(0, 1, (frames, 14, 3)), axis=0)
    positions = rest_positions().reshape(1, 14, 3) + 0.001 * gaussian_smooth(wander, 4)
    onsets = np.sort(rng.uniform(0, 60, 120))
    result = coupling(positions, FPS, onsets, rng.uniform(0.2, 1.0, len(onsets)))
    assert abs(result["z"]) < 3, result
    assert abs(result["r_speed_density"]) < 0.5 and abs(result["r_speed_velocity"]) < 0.5, result


def gaussian_smooth(values, sigma):
    return gaussian_filter1d(values, sigma, axis=0)


def test_speed_that_follows_the_note_density_and_loudness_correlates_with_both():
    # 40 s: each second has n notes of velocity n / 8 and the nod is n times as wide.
    rng = np.random.default_rng(3)
    counts = rng.integers(0, 8, 40)
    onsets = np.concatenate([s + (np.arange(n) + 0.5) / max(n, 1) for s, n in enumerate(counts)])
    velocities = np.concatenate([np.full(n, n / 8) for n in counts])
    t = np.arange(int(40 * FPS)) / FPS
    amplitude = gaussian_smooth(np.repeat(counts, int(FPS)).astype(float), 3) * 0.01 + 1e-4
    positions = nodding(t, amplitude=1.0)
    rest = rest_positions().reshape(14, 3)
    positions[:, 4:6, 2] = rest[4:6, 2] + amplitude[:, None] * np.cos(2 * np.pi * t * 2)[:, None]
    result = coupling(positions, FPS, onsets, velocities)
    assert result["r_speed_density"] > 0.8 and result["r_speed_velocity"] > 0.8, result
    assert result["r_density_velocity"] > 0.8, result  # louder where busier, in this music
    softer_when_busier = coupling(positions, FPS, onsets, 1.0 - velocities)
    assert softer_when_busier["r_density_velocity"] < 0.0, softer_when_busier
    steady = coupling(nodding(t), FPS, onsets, velocities)
    assert abs(steady["r_speed_density"]) < 0.3, steady


def test_rests_do_not_stand_for_soft_playing_in_the_velocity_figure():
    # Notes every other second, of random loudness; the body moves the same in every second that
    # has notes and rests in those without. Counting the rests as velocity 0 would give r near +0.9.
    rng = np.random.default_rng(11)
    seconds = 40
    playing = np.arange(seconds) % 2 == 0
    onsets = np.concatenate([s + np.arange(4) / 4 + 0.1 for s in range(seconds) if playing[s]])
    velocities = np.repeat(rng.uniform(0.2, 1.0, playing.sum()), 4)
    t = np.arange(int(seconds * FPS)) / FPS
    amplitude = gaussian_smooth(np.repeat(playing, int(FPS)).astype(float), 3) * 0.01 + 1e-4
    positions = nodding(t, amplitude=1.0)
    rest = rest_positions().reshape(14, 3)
    positions[:, 4:6, 2] = rest[4:6, 2] + amplitude[:, None] * np.cos(2 * np.pi * t * 2)[:, None]
    result = coupling(positions, FPS, onsets, velocities)
    assert abs(result["r_speed_velocity"]) < 0.4, result


def test_the_velocity_figure_is_judged_only_where_the_velocity_varies():
    # A piece at one dynamic (every window's mean velocity within a few of 127) has nothing for the
    # body's speed to follow: the table marks its low r(speed, velocity) as no fault; a piece whose
    # loudness varies must reach 0.3.
    from training.coupling_table import meets

    t = np.arange(int(40 * FPS)) / FPS
    positions = nodding(t)
    onsets = np.arange(0.5, 39.5, 0.5)
    steady = coupling(positions, FPS, onsets, 0.5 + 0.02 * np.sin(onsets))
    varied = coupling(positions, FPS, onsets, 0.5 + 0.3 * np.sin(onsets))
    assert steady["velocity_sd"] < 10 <= varied["velocity_sd"], (steady["velocity_sd"], varied["velocity_sd"])
    for result in (steady, varied):
        result.update(z=5.0, r_speed_density=0.5, r_speed_velocity=0.0, frozen_share=0.0)
    assert meets(steady) and not meets(varied)


def test_a_pose_that_stops_is_counted_frozen():
    t = np.arange(int(20 * FPS)) / FPS
    positions = nodding(t)
    stop = (t >= 8) & (t < 14)
    positions[stop] = positions[np.flatnonzero(stop)[0]]
    result = coupling(positions, FPS, beats_120(20), np.full(40, 0.5))
    assert result["frozen_share"] == pytest.approx(3 / 10)  # the windows 8-10, 10-12 and 12-14 s of ten


def test_the_rest_after_the_last_note_is_no_freeze():
    # Still from 12 s on, and the last note at 11.5 s: the windows from 12 s are after the music.
    # Counting them (as the first version did) gives 4 frozen windows of 10.
    t = np.arange(int(20 * FPS)) / FPS
    positions = nodding(t)
    positions[t >= 12] = positions[np.flatnonzero(t >= 12)[0]]
    assert coupling(positions, FPS, beats_120(12), np.full(24, 0.5))["frozen_share"] == 0.0


def test_a_pose_that_never_moves_is_frozen_throughout():
    still = np.repeat(rest_positions().reshape(1, 14, 3), int(10 * FPS), axis=0)
    assert coupling(still, FPS, beats_120(10), np.full(20, 0.5))["frozen_share"] == 1.0


def test_the_node_moves_a_rigid_body_from_its_rest_pose_and_its_model_adds_motion(tmp_path):
    # A 120 BPM click track through the real node in Godot: the first frame (nothing heard yet) is
    # the canonical rest pose, every bone keeps its length in every frame, the procedural gestures
    # move the body and the shipped model adds motion of its own.
    y, _ = click_track(44100, 120, 12.0, np.random.default_rng(1))
    music = tmp_path / "clicks.wav"
    write_wav(music, y, 44100)
    with_model, procedural = node_motion(music), node_motion(music, model="none")
    assert with_model.shape == procedural.shape and abs(len(procedural) - 12.0 * FPS) <= 1
    assert np.abs(procedural[0] - rest_positions()).max() < 1e-4
    for child, (_, parent, offset) in enumerate(JOINT_TABLE):
        if parent >= 0:
            lengths = np.linalg.norm(procedural[:, child] - procedural[:, parent], axis=-1)
            assert np.allclose(lengths, np.linalg.norm(offset), atol=1e-4), JOINT_TABLE[child][0]
    still = coupling(np.repeat(procedural[:1], len(procedural), axis=0), FPS, [0.5], [0.5])
    moving = coupling(procedural, FPS, np.arange(0.5, 12, 0.5), np.full(23, 0.5))
    assert still["mean_speed"] == 0 and moving["mean_speed"] > 0.005, moving
    assert np.abs(with_model - procedural).max() > 0.002  # at the shipped learned share, 0.3


def test_bad_motion_is_refused_with_a_reason():
    t = np.arange(int(10 * FPS)) / FPS
    with pytest.raises(ValueError, match="too short"):
        coupling(nodding(t[:30]), FPS, [0.5], [0.5])
    broken = nodding(t)
    broken[5, 3, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        coupling(broken, FPS, [0.5], [0.5])
    with pytest.raises(ValueError, match="no note onsets"):
        coupling(nodding(t), FPS, [], [])


def write_midi(path, notes, bpm=120):
    """notes: (start beat, length in beats, key, velocity)."""
    file = mido.MidiFile(ticks_per_beat=480)
    track = mido.MidiTrack()
    file.tracks.append(track)
    track.append(mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm), time=0))
    events = sorted([(round(s * 480), 1, mido.Message("note_on", note=k, velocity=v)) for s, _, k, v in notes] +
                    [(round((s + d) * 480), 0, mido.Message("note_off", note=k, velocity=0)) for s, d, k, _ in notes],
                    key=lambda e: (e[0], e[1]))
    now = 0
    for tick, _, message in events:
        track.append(message.copy(time=tick - now))
        now = tick
    file.save(path)
    return path


def test_the_notes_of_a_midi_file_come_from_the_engine_at_their_times(tmp_path):
    notes = [(b * 0.5, 0.25, 60 + b % 5, 20 + 6 * b) for b in range(16)] + [(4.0, 1.0, 48, 127)]
    times, velocities = midi_onsets(write_midi(tmp_path / "notes.mid", notes), default_cli())
    events, loudest = merge_onsets(times, velocities)
    played = np.arange(16) * 0.25  # seconds at 120 BPM
    assert len(events) == 16
    assert np.all(events - played >= 0) and np.all(events - played <= 0.011)  # frame k sees notes before k / 100
    expected = np.array([20 + 6 * b for b in range(16)]) / 127
    expected[8] = 1.0  # the chord at beat 4 sounds with its loudest note
    assert np.allclose(loudest, expected, atol=1e-6)


def test_the_command_prints_the_figures_and_refuses_a_wrong_shape(tmp_path, capsys):
    midi = write_midi(tmp_path / "beat.mid", [(b, 0.5, 60, 90) for b in range(40)])
    t = np.arange(int(20 * FPS)) / FPS
    np.save(tmp_path / "nod.npy", nodding(t))
    assert main(["--joints", str(tmp_path / "nod.npy"), "--notes", str(midi), "--json", str(tmp_path / "c.json")]) == 0
    out = capsys.readouterr().out
    assert "BA " in out and "z +" in out and (tmp_path / "c.json").exists()
    np.save(tmp_path / "flat.npy", np.zeros((600, 13)))
    assert main(["--joints", str(tmp_path / "flat.npy"), "--notes", str(midi)]) == 2
    assert "expected (frames, 14, 3)" in capsys.readouterr().err


def short_performance(path, bars=24, render=True):
    """The first `bars` bars of the evaluation set's waltz (a melody over oom-pah-pah, accented
    downbeats, a crescendo and diminuendo, 168 BPM with a hand's timing), rendered: about 1.1 s a bar."""
    piece = PIECES["waltz"]()
    piece.notes = [note for note in piece.notes if note.beat < 3 * bars]
    midi = path / "waltz.mid"
    write_performance(piece, midi)
    if render:
        render_midi(midi, path / "waltz.wav")
    return midi, path / "waltz.wav"


WALTZ_BEAT = 60 / 168  # seconds
# The joints of the bake of a MIDI file and of the file played live, apart on average over the frames
# and joints: live notes come up to a display frame (33 ms) early, and the bake knows where the piece
# ends (the performance arc). Measured on the short waltz: 5.4 mm (19 mm at worst); 19.4 mm when
# tools/node_motion.gd lost the first display frame's notes (sent before Godot's main loop ran, so
# every stroke of the note pulse after the first note went the other way).
LIVE_TOLERANCE_METRES = 0.010


def assert_follows(positions, onsets, what):
    """Issue 13's targets, and the same motion half a beat (~0.18 s) off the notes fails the alignment."""
    result = coupling(positions, FPS, *onsets)
    assert result["z"] >= 3 and result["r_speed_density"] >= 0.3 and result["r_speed_velocity"] >= 0.3, (what, result)
    assert result["frozen_share"] == 0.0, (what, result)
    late = coupling(positions[int(round(0.5 * WALTZ_BEAT * FPS)):], FPS, *onsets)
    assert late["z"] < 3, (what, late)


def test_the_node_follows_an_expressive_performance_and_the_same_motion_half_a_beat_late_does_not(tmp_path):
    # Issue 13's targets on 26 s of an expressive performance through the real node (the shipped blend and the
    # procedural gestures alone): beat alignment 3 sd above random, speed correlated with the notes'
    # density and loudness, never frozen. The same motion half a beat off the notes must
    # fail the alignment: a node whose motion ignored the notes' timing (still points between the
    # notes, as the sway and nod had before) or followed only their strength fails the first part.
    midi, audio = short_performance(tmp_path)
    onsets = midi_onsets(midi)
    for model in (None, "none"):
        assert_follows(node_motion(audio, model=model), onsets, ("audio", model))


def test_the_node_follows_the_performance_from_its_midi_file_and_played_live(tmp_path):
    # The same targets on the MIDI paths: the node's bake of the file, and the file played to the
    # node through InputEventMIDI at its own times (midi_input on, 30 fps of game time). Both come
    # from the same notes, so their motion agrees (LIVE_TOLERANCE_METRES).
    midi, _ = short_performance(tmp_path, render=False)
    onsets = midi_onsets(midi)
    motions = {}
    for path in ("file", "live"):
        for model in (None, "none"):
            motions[path, model] = node_motion(midi, model=model, path=path)
            assert_follows(motions[path, model], onsets, (path, model))
    file, live = motions["file", "none"], motions["live", "none"]
    assert file.shape == live.shape
    apart = np.linalg.norm(file - live, axis=-1).mean()
    assert apart < LIVE_TOLERANCE_METRES, apart


def test_a_file_played_live_moves_as_its_bake_from_the_first_chord(tmp_path):
    # The chorale's first 8 chords (4 voices spread by a hand's timing, so many span two display
    # frames live; the sustain pedal every 2 chords): played live they must give the bake's motion,
    # strokes of the note pulse included. Measured: 3.2 mm apart on average (16.7 mm at worst); 19.4 mm
    # when the first chord, sent before Godot's main loop ran, never reached the node: the pulse's
    # alternation was one chord off, every stroke the other way.
    piece = PIECES["chorale"]()
    piece.notes = [note for note in piece.notes if note.beat < 8]
    midi = tmp_path / "chorale.mid"
    write_performance(piece, midi)
    file, live = (node_motion(midi, model="none", path=path) for path in ("file", "live"))
    assert file.shape == live.shape
    apart = np.linalg.norm(file - live, axis=-1)
    assert apart.mean() < 0.008, apart.mean()
    # The first chord moves the body live as in the bake: the head's forward lean over its stroke.
    first = slice(1, int(FPS))
    lean = [(motion[first, 5, 2] - motion[first, 0, 2]).mean() for motion in (file, live)]
    assert abs(lean[0]) > 0.005 and lean[0] * lean[1] > 0 and abs(lean[1] - lean[0]) < 0.5 * abs(lean[0]), lean


def test_the_shipped_model_leaves_a_silent_character_in_its_own_pose(tmp_path):
    # In silence every bone of the node's character with the shipped model points within 2 degrees
    # of where it points without it (the raw learned offsets held the shoulders ~15 degrees off).
    music = tmp_path / "silence.wav"
    write_wav(music, np.zeros(44100 * 6, dtype=np.float32), 44100)
    with_model, without = node_motion(music), node_motion(music, model="none")
    worst = 0.0
    for child, (_, parent, _) in enumerate(JOINT_TABLE):
        if parent >= 0:
            a, b = with_model[:, child] - with_model[:, parent], without[:, child] - without[:, parent]
            cosine = (a * b).sum(-1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
            worst = max(worst, float(np.degrees(np.arccos(np.clip(cosine, -1, 1))).max()))
    assert worst < 2.0, worst
