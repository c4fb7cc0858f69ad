"""training/: the canonical joint table, MediaPipe mapping, pairing, splitting, scaling, mirroring,
time-stretch and atomic writes, on small data made here; and the real pianist pipeline on the
cached MediaPipe output when `python3 -m training.dataset pianist` has been run on the host."""

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from training.atomic import save_npy
from training.engine_features import pair_frames
from training.gaps import fill_gaps
from training.mediapipe_joints import LABEL_SWAP, map_pose
from training.preprocess import MinMaxScaler, build_dataset, hip_centred, split_by_time, stretched_take
from training.skeleton import JOINT_INDEX, JOINT_TABLE, JOINTS, MIRROR, mirror_left_right, rest_positions
from training.take import build_take, load_take, resample_frames
from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]
PIANIST_POSE = REPO / "build" / "dataset" / "pose" / "pianist"
PIANIST_VIDEO = REPO / "build" / "dataset" / "sources" / "pianist.avi"


def test_joint_table_matches_the_cpp_canonical_body():
    source = (REPO / "gdextension/core/body/canonical_body.cpp").read_text()
    rows = re.findall(r'\{"(\w+)", (-?\d+), \{(-?[\d.]+)f, (-?[\d.]+)f, (-?[\d.]+)f\}', source)
    assert [(n, int(p), (float(x), float(y), float(z))) for n, p, x, y, z in rows] == list(JOINT_TABLE)
    assert rest_positions()[JOINT_INDEX["Head"]][1] == pytest.approx(1.54)


# --- mirroring ---------------------------------------------------------------------------------

def asymmetric_pose():
    pose = rest_positions()
    pose[JOINT_INDEX["LeftHand"]] += (0.0, 0.3, 0.2)  # left hand raised and forward
    return pose


def test_mirroring_swaps_sides_and_negates_x():
    pose = asymmetric_pose()
    mirrored = mirror_left_right(pose[None])[0]
    right_hand = mirrored[JOINT_INDEX["RightHand"]]
    assert right_hand == pytest.approx(pose[JOINT_INDEX["LeftHand"]] * (-1, 1, 1))
    assert right_hand[1] > mirrored[JOINT_INDEX["LeftHand"]][1] + 0.29  # now the right hand is raised
    assert mirrored[JOINT_INDEX["Head"]] == pytest.approx(pose[JOINT_INDEX["Head"]])
    assert mirrored == pytest.approx(rest_positions() + np.where(np.arange(14)[:, None] == JOINT_INDEX["RightHand"],
                                                                 [0.0, 0.3, 0.2], 0.0))


def test_mirroring_twice_is_identity_and_pairs_every_side():
    poses = np.random.default_rng(1).normal(size=(5, 14, 3))
    assert mirror_left_right(mirror_left_right(poses)) == pytest.approx(poses)
    assert sorted(JOINTS[i] for i in MIRROR) == sorted(JOINTS)
    assert all(JOINTS[MIRROR[JOINT_INDEX[f"Left{p}"]]] == f"Right{p}" for p in ("Shoulder", "UpperArm", "LowerArm", "Hand"))


# --- MediaPipe -> canonical joints ------------------------------------------------------------

def mediapipe_frames(count=40, seed=0, raise_left_wrist=0.0):
    """A performer facing the camera in MediaPipe world axes (x image right, y down, z away from
    the camera): their left (+x) shoulder, elbow, wrist, a nose in front of the ears (towards -z)."""
    world = np.zeros((33, 3))
    named = {0: (0.0, -0.62, -0.10), 7: (0.07, -0.60, 0.0), 8: (-0.07, -0.60, 0.0),
             11: (0.18, -0.45, 0.0), 12: (-0.18, -0.45, 0.0), 13: (0.25, -0.20, -0.05), 14: (-0.25, -0.20, -0.05),
             15: (0.20, -0.05 - raise_left_wrist, -0.30), 16: (-0.20, -0.05, -0.30), 23: (0.10, 0.0, 0.0), 24: (-0.10, 0.0, 0.0)}
    for i, p in named.items():
        world[i] = p
    frames = np.repeat(world[None], count, axis=0)
    frames += np.random.default_rng(seed).normal(scale=0.002, size=frames.shape)
    return frames, np.ones((count, 33))


def test_mapping_puts_the_left_hand_at_plus_x_forward_and_up_is_y():
    world, visibility = mediapipe_frames()
    joints, valid, report = map_pose(world, visibility)
    assert valid.all() and not report["labels_swapped"]
    mean = joints.mean(axis=0)
    assert mean[JOINT_INDEX["LeftHand"]][0] > 0.15 and mean[JOINT_INDEX["RightHand"]][0] < -0.15
    assert mean[JOINT_INDEX["LeftHand"]][2] > 0.25  # hands forward of the body: +Z
    assert mean[JOINT_INDEX["Head"]][1] > mean[JOINT_INDEX["Neck"]][1] > mean[JOINT_INDEX["UpperChest"]][1] > \
        mean[JOINT_INDEX["Chest"]][1] > mean[JOINT_INDEX["Spine"]][1] > mean[JOINT_INDEX["Hips"]][1]
    assert mean[JOINT_INDEX["Hips"]] == pytest.approx([0, 0, 0], abs=0.01)
    assert mean[JOINT_INDEX["LeftShoulder"]][0] == pytest.approx(0.18 * 3 / 17, abs=0.01)


def test_labels_that_contradict_the_facing_are_swapped():
    world, visibility = mediapipe_frames(raise_left_wrist=0.2)
    straight = map_pose(world, visibility)[0]
    joints, _, report = map_pose(world[:, LABEL_SWAP], visibility)  # left labels on the right side
    assert report["labels_swapped"]
    assert joints.mean(axis=0) == pytest.approx(straight.mean(axis=0), abs=0.01)


def test_a_mirrored_video_gives_back_the_real_performer():
    world, visibility = mediapipe_frames(raise_left_wrist=0.2)
    straight = map_pose(world, visibility)[0].mean(axis=0)
    # what MediaPipe sees in the mirror image: a performer raising the hand on the image's left,
    # labelled as their right
    seen = world[:, LABEL_SWAP] * (-1, 1, 1)
    naive = map_pose(seen, visibility)[0].mean(axis=0)
    assert naive[JOINT_INDEX["RightHand"]][1] > naive[JOINT_INDEX["LeftHand"]][1] + 0.15
    joints, _, report = map_pose(seen, visibility, mirrored_video=True)
    assert report["mirrored_video"] and not report["labels_swapped"]
    assert joints.mean(axis=0) == pytest.approx(straight, abs=0.01)


def test_a_performer_filmed_from_the_side_is_turned_to_face_plus_z():
    world, visibility = mediapipe_frames()
    angle = np.radians(70)
    turn = np.array([[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]])
    joints, _, report = map_pose(world @ turn.T, visibility)
    assert abs(report["heading_turn_degrees"]) == pytest.approx(70, abs=2)
    assert joints.mean(axis=0)[JOINT_INDEX["LeftHand"]][2] > 0.25


def test_short_gaps_are_interpolated_and_long_ones_reported_invalid():
    world, visibility = mediapipe_frames(count=60)
    world[10:14] = np.nan          # no pose found: 4 frames
    visibility[30:50, 15] = 0.05   # left wrist lost for 20 frames
    joints, valid, report = map_pose(world, visibility, max_gap=8)
    assert valid[10:14].all() and np.isfinite(joints[10:14]).all()
    assert report["frames_interpolated"] == 4
    assert not valid[30:50].any() and valid[:30].all() and valid[50:].all()
    assert report["long_gaps"] == [[30, 50]] and np.isnan(joints[30:50]).all()


def test_fill_gaps_is_linear_and_leaves_open_ends_missing():
    values = np.array([0.0, np.nan, np.nan, 3.0, np.nan])
    filled, missing = fill_gaps(values, np.isnan(values), max_gap=5)
    assert filled[:4] == pytest.approx([0, 1, 2, 3]) and missing.tolist() == [False] * 4 + [True]


def test_bad_landmark_arrays_are_refused():
    with pytest.raises(ValueError, match="33, 3"):
        map_pose(np.zeros((5, 17, 3)), np.ones((5, 17)))
    with pytest.raises(ValueError, match="no frame"):
        map_pose(np.full((5, 33, 3), np.nan), np.ones((5, 33)))


# --- pairing, resampling ----------------------------------------------------------------------

def test_pairing_by_time_drops_what_only_one_side_has():
    pose_index, feature_index, report = pair_frames(100, 90, 30, pose_start=0.5, audio_start=0.0)
    assert (feature_index - pose_index == 15).all()
    assert pose_index[0] == 0 and pose_index[-1] == 74 and report["pose_frames_dropped_end"] == 25
    pose_index, feature_index, report = pair_frames(100, 200, 30, pose_start=0.0, audio_start=1.0)
    assert pose_index[0] == 30 and feature_index[0] == 0 and report["pose_frames_dropped_start"] == 30
    with pytest.raises(ValueError, match="do not overlap"):
        pair_frames(10, 10, 30, pose_start=5.0)


def test_resampling_interpolates_and_never_bridges_an_invalid_frame():
    values = np.arange(10, dtype=float)[:, None]
    valid = np.ones(10, dtype=bool)
    valid[5] = False
    values[5] = np.nan  # an invalid frame holds NaN, as in a take
    out, out_valid = resample_frames(values, valid, np.array([0.5, 2.25, 4.0, 4.5, 5.5, 6.0, 9.0]))
    assert out[[0, 1, 2, 5, 6], 0] == pytest.approx([0.5, 2.25, 4.0, 6.0, 9.0])
    assert out_valid.tolist() == [True, True, True, False, False, True, True]
    assert np.isnan(out[[3, 4], 0]).all()


def test_cubic_resampling_passes_through_the_frames_and_never_bridges_an_invalid_frame():
    t = np.arange(60) / 30
    values = np.sin(2 * np.pi * 1.3 * t)[:, None]
    valid = np.ones(60, dtype=bool)
    valid[30:33] = False
    values[30:33] = np.nan
    positions = np.arange(0, 59.01, 0.3)  # 30 -> 100 frames/s
    cubic, cubic_valid = resample_frames(values, valid, positions, cubic=True)
    linear, linear_valid = resample_frames(values, valid, positions)
    assert cubic_valid.tolist() == linear_valid.tolist() and np.isnan(cubic[~cubic_valid]).all()
    exact = np.isclose(positions, np.round(positions)) & cubic_valid
    assert cubic[exact, 0] == pytest.approx(values[np.round(positions[exact]).astype(int), 0], abs=1e-12)
    truth = np.sin(2 * np.pi * 1.3 * positions / 30)
    cubic_error = np.abs(cubic[cubic_valid, 0] - truth[cubic_valid]).max()
    assert cubic_error < 0.2 * np.abs(linear[linear_valid, 0] - truth[linear_valid]).max()
    single = np.ones(5, dtype=bool)
    single[1] = single[3] = False  # runs of one frame resample to themselves, at their own position only
    out, out_valid = resample_frames(np.arange(5.0)[:, None], single, np.array([0.0, 0.5, 2.0, 4.0]), cubic=True)
    assert out_valid.tolist() == [True, False, True, True] and out[[0, 2, 3], 0].tolist() == [0.0, 2.0, 4.0]


# --- split, scaling ---------------------------------------------------------------------------

def test_no_test_frame_lies_within_the_gap_of_a_train_frame():
    valid = np.ones(3000, dtype=bool)
    valid[1200:1210] = False
    segments = split_by_time(valid, segment_frames=300, gap_frames=30, test_fraction=0.3,
                             rng=np.random.default_rng(4))
    train = np.concatenate([np.arange(s, e) for s, e, split in segments if split == "train"])
    test = np.concatenate([np.arange(s, e) for s, e, split in segments if split == "test"])
    assert len(test) >= 600 and len(train) > 1500
    assert np.abs(train[:, None] - test[None, :]).min() >= 30
    assert not np.isin(np.arange(1200, 1210), np.concatenate([train, test])).any()


def test_scaler_maps_training_range_to_minus_one_one_and_leaves_test_unclipped():
    train = np.array([[0.0, 5.0, 1.0], [10.0, 7.0, 1.0]])
    scaler = MinMaxScaler.fit(train)
    assert scaler.transform(train) == pytest.approx(np.array([[-1, -1, 0], [1, 1, 0]]))
    assert scaler.transform([[20.0, 6.0, 3.0]]) == pytest.approx(np.array([[3.0, 0.0, 0.0]]))
    assert scaler.inverse(scaler.transform([[2.5, 6.5, 1.0]])) == pytest.approx(np.array([[2.5, 6.5, 1.0]]))
    with pytest.raises(ValueError, match="NaN"):
        MinMaxScaler.fit([[np.nan]])


def test_hip_centring_puts_hips_at_the_origin():
    joints = rest_positions()[None] + np.array([1.0, 2.0, 3.0])
    assert hip_centred(joints)[0, JOINT_INDEX["Hips"]] == pytest.approx([0, 0, 0])
    assert hip_centred(joints)[0, JOINT_INDEX["Head"]] == pytest.approx([0, 0.59, 0])


# --- a synthetic take through the real CLI, split, augmented -------------------------------------

def write_tone(path, seconds, sr=22050):
    t = np.arange(int(seconds * sr)) / sr
    write_wav(path, 0.3 * np.sin(2 * np.pi * 440 * t) * (0.5 + 0.5 * np.sin(2 * np.pi * 2 * t)), sr)
    return path


def swaying_joints(frames, fps):
    t = np.arange(frames) / fps
    joints = np.repeat(rest_positions()[None], frames, axis=0)
    joints[:, JOINT_INDEX["LeftHand"], 1] += 0.1 * np.sin(2 * np.pi * 0.5 * t)  # only the left hand moves
    joints += np.array([0.3, 0.0, -0.2])  # off the origin: hip-centring removes it
    return joints


@pytest.fixture(scope="module")
def synthetic_dataset(tmp_path_factory):
    work = tmp_path_factory.mktemp("take")
    fps = 30
    joints = swaying_joints(40 * fps, fps)
    valid = np.ones(len(joints), dtype=bool)
    valid[400:460] = False  # a long pose gap: NaN, as mapping leaves it
    joints[~valid] = np.nan
    meta = build_take(work / "take", joints, valid, fps, write_tone(work / "tone.wav", 40.0), {"kind": "test"})
    manifest = build_dataset([work / "take"], work / "set", segment_seconds=5.0, test_fraction=0.25,
                             gap_seconds=1.0, slice_seconds=1.0, stretch_rates=(1.25,), mirror=True, seed=3)
    return work, meta, manifest


def test_a_take_at_100_frames_per_second_from_a_30_fps_pose(tmp_path):
    joints = swaying_joints(6 * 30, 30)
    meta = build_take(tmp_path / "take", joints, np.ones(len(joints), dtype=bool), 30,
                      write_tone(tmp_path / "tone.wav", 6.0), {"kind": "test"}, frame_rate=100)
    arrays, _ = load_take(tmp_path / "take")
    assert meta["fps"] == 100 and meta["frames"] == 597  # frames 0..596 (5.96 s) lie within the pose's 0..5.967 s
    assert meta["pose_resampling"]["method"].startswith("cubic") and meta["pose_resampling"]["from_fps"] == 30
    assert json.loads((tmp_path / "take" / "features.schema.json").read_text())["frame_rate"] == 100
    assert arrays["time"][:3] == pytest.approx([0.0, 0.01, 0.02])
    t = np.arange(597) / 100
    hand = arrays["joints"][:, JOINT_INDEX["LeftHand"], 1] - arrays["joints"][:, JOINT_INDEX["Hips"], 1]
    expected = rest_positions()[JOINT_INDEX["LeftHand"], 1] - rest_positions()[0, 1] + 0.1 * np.sin(2 * np.pi * 0.5 * t)
    assert hand == pytest.approx(expected, abs=1e-4)


def test_take_pairs_every_pose_frame_with_the_cli_frames(synthetic_dataset):
    work, meta, _ = synthetic_dataset
    arrays, saved = load_take(work / "take")
    schema = json.loads((work / "take" / "features.schema.json").read_text())
    assert saved == meta and meta["frames"] == 1200 and meta["features"] == [c["name"] for c in schema["channels"]]
    assert meta["valid_frames"] == 1140 and not arrays["valid"][400:460].any()
    assert arrays["features"] == pytest.approx(np.load(work / "take" / "features.npy")[:1200])
    assert meta["pairing"]["feature_frames_unused"] == 1  # the CLI's frame at exactly 40 s


def test_dataset_scaler_is_fitted_on_train_only(synthetic_dataset):
    work, _, manifest = synthetic_dataset
    scaler = json.loads((work / "set" / "scaler.json").read_text())
    frames = np.load(work / "set" / "frames.npz")
    train_ids = [i for i, s in enumerate(manifest["segments"]) if s["split"] == "train"]
    is_train = np.isin(frames["segment"], train_ids)
    channels_varying = np.array(scaler["features"]["max"]) > np.array(scaler["features"]["min"])
    assert frames["x"][is_train][:, channels_varying].min(axis=0) == pytest.approx(-1, abs=1e-6)
    assert frames["x"][is_train][:, channels_varying].max(axis=0) == pytest.approx(1, abs=1e-6)
    lh_y = manifest["coordinates"].index("LeftHand.y")
    assert frames["y"][is_train][:, lh_y].min() == pytest.approx(-1, abs=1e-6)
    hips = [manifest["coordinates"].index(f"Hips.{a}") for a in "xyz"]
    assert (frames["y"][:, hips] == 0).all()


def test_dataset_split_augmentations_and_slices(synthetic_dataset):
    work, _, manifest = synthetic_dataset
    segments = manifest["segments"]
    assert {s["variant"] for s in segments if s["split"] == "train"} == {"original", "original+mirror", "stretch1.25",
                                                                         "stretch1.25+mirror"}
    assert {s["variant"] for s in segments if s["split"] == "test"} == {"original"}
    train_seconds = [s["source_seconds"] for s in segments if s["split"] == "train"]
    test_seconds = [s["source_seconds"] for s in segments if s["split"] == "test"]
    for a, b in train_seconds:
        for c, d in test_seconds:
            assert b <= c - 1.0 + 0.05 or a >= d + 1.0 - 0.05, (a, b, c, d)
    for s in segments:  # the pose gap at frames 400-460 (320-368 once stretched) is in no segment
        gap = (320, 368) if s["variant"].startswith("stretch") else (400, 460)
        assert s["end"] <= gap[0] or s["start"] >= gap[1], s
    assert np.isfinite(np.load(work / "set" / "frames.npz")["y"]).all()
    stretched = [s for s in segments if s["variant"] == "stretch1.25"]
    assert sum(s["end"] - s["start"] for s in stretched) == pytest.approx(
        sum(s["end"] - s["start"] for s in segments if s["variant"] == "original" and s["split"] == "train") / 1.25, rel=0.02)
    train, test = np.load(work / "set" / "train.npz"), np.load(work / "set" / "test.npz")
    assert train["x"].shape[1:] == (30, len(manifest["features"])) and train["y"].shape[1:] == (30, 42)
    assert len(test["x"]) == 10  # 2 test blocks of 5 s, 1 s slices
    # the mirrored copy moves the right hand, not the left
    frames = np.load(work / "set" / "frames.npz")
    coords = manifest["coordinates"]
    for variant, moving, still in (("original", "LeftHand.y", "RightHand.y"), ("original+mirror", "RightHand.y", "LeftHand.y")):
        ids = [i for i, s in enumerate(segments) if s["variant"] == variant]
        y = frames["y"][np.isin(frames["segment"], ids)]
        assert y[:, coords.index(moving)].std() > 0.3 and y[:, coords.index(still)].std() < 1e-6


def test_time_stretch_reanalyses_the_audio(synthetic_dataset):
    """A 2 Hz tremolo played 1.25 times faster repeats at 2.5 Hz in the re-analysed RMS channel."""
    work, _, manifest = synthetic_dataset
    frames = np.load(work / "set" / "frames.npz")
    rms = manifest["features"].index("rms")
    periods = {}
    for variant in ("original", "stretch1.25"):
        segment = next(i for i, s in enumerate(manifest["segments"]) if s["variant"] == variant and s["end"] - s["start"] >= 90)
        x = frames["x"][frames["segment"] == segment][:, rms]
        spectrum = np.abs(np.fft.rfft(x - x.mean(), n=4096))
        periods[variant] = np.fft.rfftfreq(4096, 1 / 30)[np.argmax(spectrum)]
    assert periods["original"] == pytest.approx(2.0, abs=0.1)
    assert periods["stretch1.25"] == pytest.approx(2.5, abs=0.12)


def test_a_failed_write_leaves_no_file(tmp_path):
    class Unsaveable:
        def __array__(self, *args, **kwargs):
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        save_npy(tmp_path / "out.npy", Unsaveable())
    assert list(tmp_path.iterdir()) == []


def test_a_failed_take_leaves_neither_a_take_nor_its_staging_folder(tmp_path):
    (tmp_path / "not_audio.wav").write_bytes(b"RIFF" + b"\0" * 40)
    joints = np.repeat(rest_positions()[None], 10, axis=0)
    with pytest.raises(RuntimeError, match="ffprobe|ffmpeg|cadenza-cli"):
        build_take(tmp_path / "take", joints, np.ones(10, dtype=bool), 30, tmp_path / "not_audio.wav", {"kind": "test"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not_audio.wav"]


def test_files_outside_the_checkout_are_copied_in_for_the_toolchain_root(tmp_path):
    from training.dataset import REPO as checkout, within_checkout

    outside = tmp_path / "performance.wav"
    outside.write_bytes(b"audio")
    sources = checkout / "build" / "test-sources"
    try:
        copy = within_checkout(outside, sources)
        assert copy == sources / "performance.wav" and copy.read_bytes() == b"audio"
        assert within_checkout(copy, sources / "elsewhere") == copy  # already inside: used where it is
    finally:
        shutil.rmtree(sources, ignore_errors=True)


# --- the real pianist ------------------------------------------------------------------------------

@pytest.mark.skipif(not (PIANIST_POSE / "world.npy").exists() or not PIANIST_VIDEO.exists(),
                    reason="no cached pianist pose: run `python3 -m training.dataset pianist` on the host "
                           "(fetches musicalgestures from PyPI, runs MediaPipe in a Python 3.11 venv)")
def test_pianist_pipeline_on_the_cached_pose(tmp_path):
    from training.takes import video_take

    meta = video_take(PIANIST_POSE, PIANIST_VIDEO, tmp_path / "take", min_visibility=0.3, max_gap=8)
    mapping = meta["source"]["mapping"]
    assert meta["fps"] == 30 and meta["frames"] == 2925 and meta["valid_frames"] >= 2900
    assert meta["pairing"]["feature_offset_frames"] == 0 and not mapping["labels_swapped"]
    assert min(mapping["visibility_mean"].values()) > 0.8
    arrays, _ = load_take(tmp_path / "take")
    centred = hip_centred(arrays["joints"][arrays["valid"]])
    mean = centred.mean(axis=0)
    assert mean[JOINT_INDEX["LeftHand"]][0] > mean[JOINT_INDEX["RightHand"]][0] + 0.15  # left hand at +X
    assert mean[JOINT_INDEX["LeftHand"]][2] > 0.1 and mean[JOINT_INDEX["RightHand"]][2] > 0.1  # on the keys, in front
    assert 0.4 < mean[JOINT_INDEX["Head"]][1] < 0.7  # head above the hips, metres
    manifest = build_dataset([tmp_path / "take"], tmp_path / "set", stretch_rates=(), mirror=True)
    assert manifest["counts"]["test"]["frames"] == 600 and manifest["counts"]["train"]["frames"] >= 2 * 2200
    # time-stretched by 1.1: the re-analysed RMS lines up with the original's at frame k * 1.1, not a frame off
    _, _, features, _ = stretched_take(tmp_path / "take", arrays, meta, 1.1)
    rms = meta["features"].index("rms")
    original = np.interp(np.arange(len(features)) * 1.1, np.arange(len(arrays["features"])), arrays["features"][:, rms])
    correlation = {lag: np.corrcoef(original[10 + lag:-10 + lag], features[10:-10, rms])[0, 1] for lag in (-2, 0, 2)}
    assert correlation[0] > 0.9 and correlation[0] > max(correlation[-2], correlation[2])
