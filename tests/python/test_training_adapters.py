"""training.adapters: BVH (parsing, forward kinematics), CSV/TSV positions, C3D and the Sarasua
layout, each on a tiny file written here, mapped to the 14 canonical joints and made into a take."""


import numpy as np
import pytest

from training.adapters import load, match_joints, to_canonical
from training.adapters.bvh import BvhError, forward_kinematics, parse_bvh
from training.adapters.sarasua import recording_files
from training.skeleton import JOINT_INDEX, JOINT_TABLE, JOINTS, rest_positions
from training.take import load_take
from training.takes import main as takes_main, motion_take
from training.wav import write_wav

MIXAMO = dict(zip(JOINTS, ("Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftShoulder", "LeftArm",
                           "LeftForeArm", "LeftHand", "RightShoulder", "RightArm", "RightForeArm", "RightHand")))
MVN = dict(zip(JOINTS, ("Pelvis", "L3", "T12", "T8", "Neck", "Head", "LeftShoulder", "LeftUpperArm", "LeftForeArm",
                        "LeftHand", "RightShoulder", "RightUpperArm", "RightForeArm", "RightHand")))


def write_tone(path, seconds, sr=22050):
    t = np.arange(int(seconds * sr)) / sr
    write_wav(path, 0.3 * np.sin(2 * np.pi * 330 * t), sr)
    return path


def bvh_text(frames, names=None, root_x_rotation=0.0, fps=30):
    """The canonical body in centimetres as a BVH (a leg and an End Site thrown in), every joint
    with ZXY rotation channels; frames: list of {joint: (z, x, y) degrees}."""
    names = names or {j: j for j in JOINTS}
    children = {i: [c for c, (_, p, _) in enumerate(JOINT_TABLE) if p == i] for i in range(len(JOINTS))}
    lines = ["HIERARCHY"]

    def emit(i, depth):
        name, _, offset = JOINT_TABLE[i]
        pad = "  " * depth
        channels = "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation" if i == 0 else "3 Zrotation Xrotation Yrotation"
        lines.append(f"{pad}{'ROOT' if i == 0 else 'JOINT'} {names[name]}")
        lines.append(pad + "{")
        lines.append(f"{pad}  OFFSET {' '.join(f'{100 * v:g}' for v in offset)}")
        lines.append(f"{pad}  CHANNELS {channels}")
        for c in children[i]:
            emit(c, depth + 1)
        if i == 0:
            lines.extend([f"{pad}  JOINT LeftUpLeg", pad + "  {", f"{pad}    OFFSET 10 -5 0", f"{pad}    CHANNELS 3 Zrotation Xrotation Yrotation",
                          f"{pad}    End Site", pad + "    {", f"{pad}      OFFSET 0 -40 0", pad + "    }", pad + "  }"])
        if not children[i]:
            lines.extend([f"{pad}  End Site", pad + "  {", f"{pad}    OFFSET 0 5 0", pad + "  }"])
        lines.append(pad + "}")

    emit(0, 0)
    order = [JOINTS[0]]  # joints in the order their channels appear: depth first, the leg last

    def visit(i):
        for c in children[i]:
            order.append(JOINTS[c])
            visit(c)

    visit(0)
    order.append("LeftUpLeg")
    lines += ["MOTION", f"Frames: {len(frames)}", f"Frame Time: {1 / fps:.7f}"]
    for rotations in frames:
        values = []
        for joint in order:
            if joint == JOINTS[0]:
                values += [0, 0, 0]
            z, x, y = rotations.get(joint, (0, 0, 0))
            if joint == JOINTS[0]:
                x += root_x_rotation
            values += [z, x, y]
        lines.append(" ".join(f"{v:g}" for v in values))
    return "\n".join(lines) + "\n"


def test_bvh_forward_kinematics_gives_known_positions():
    text = bvh_text([{}, {"LeftUpperArm": (90, 0, 0)}, {"Spine": (0, 0, 90)}])
    joints, motion, frame_time = parse_bvh(text)
    names = [n for n, *_ in joints]
    positions = forward_kinematics(joints, motion) / 100.0
    canonical = [names.index(j) for j in JOINTS]
    rest = rest_positions()
    assert positions[0, canonical] == pytest.approx(rest, abs=1e-9)
    assert positions[0, names.index("LeftUpLeg")] == pytest.approx([0.10, 0.90, 0.0])
    # the left upper arm turned 90 degrees about Z: elbow and hand straight up from the shoulder
    shoulder = rest[JOINT_INDEX["LeftUpperArm"]]
    assert positions[1, names.index("LeftLowerArm")] == pytest.approx(shoulder + [0, 0.28, 0], abs=1e-9)
    assert positions[1, names.index("LeftHand")] == pytest.approx(shoulder + [0, 0.53, 0], abs=1e-9)
    assert positions[1, names.index("RightHand")] == pytest.approx(rest[JOINT_INDEX["RightHand"]], abs=1e-9)
    # the spine turned 90 degrees about Y: the left arm now points to -Z (Ry maps +X to -Z)
    spine = rest[JOINT_INDEX["Spine"]]
    hand = positions[2, names.index("LeftHand")]
    assert hand == pytest.approx(spine + [0, rest[JOINT_INDEX["LeftHand"], 1] - spine[1], -(rest[JOINT_INDEX["LeftHand"], 0])], abs=1e-9)
    assert frame_time == pytest.approx(1 / 30)


def test_bvh_with_mixamo_names_z_up_maps_to_the_canonical_body(tmp_path):
    path = tmp_path / "take.bvh"
    path.write_text(bvh_text([{}, {}, {"LeftUpperArm": (90, 0, 0)}], names={f"{k}": f"mixamorig:{v}" for k, v in MIXAMO.items()},
                             root_x_rotation=90.0, fps=60))
    joints, valid, fps, report = load("bvh", path)
    assert report["convention"] == "Mixamo" and report["up_axis"] == "+Z" and report["scale_to_metres"] == 0.01
    assert fps == pytest.approx(60, rel=1e-4) and valid.all()  # Frame Time: 0.0166667
    centred = joints - joints[:, JOINT_INDEX["Hips"]][:, None]  # the root turned about itself, not the origin
    rest = rest_positions() - rest_positions()[JOINT_INDEX["Hips"]]
    assert centred[0] == pytest.approx(rest, abs=1e-6)
    assert centred[2, JOINT_INDEX["LeftHand"]] == pytest.approx(rest[JOINT_INDEX["LeftUpperArm"]] + [0, 0.53, 0], abs=1e-6)


@pytest.mark.parametrize("damage, message", [
    (lambda t: t.rsplit(" ", 1)[0], "truncated"),
    (lambda t: t.replace("Zrotation", "Wrotation", 1), "unknown channel"),
    (lambda t: t[:t.rindex("\n", 0, -1)] + "\n1 2 x" + t[t.rindex("\n", 0, -1) + 6:], "not a number"),
    (lambda t: t.replace("HIERARCHY", "HIERARCHIE"), "expected 'HIERARCHY'"),
    (lambda t: t.split("MOTION")[0], "ends early"),
    (lambda t: t.replace("Frames: 2", "Frames: 3"), "truncated"),
])
def test_corrupt_bvh_is_refused_with_a_clear_error(damage, message):
    with pytest.raises(BvhError, match=message):
        parse_bvh(damage(bvh_text([{}, {}])))


def test_missing_joints_are_named():
    names = [MIXAMO[j] for j in JOINTS if j != "LeftHand"]
    with pytest.raises(ValueError, match="lacks LeftHand"):
        match_joints(names)
    with pytest.raises(ValueError, match="unit"):
        to_canonical(np.repeat(rest_positions()[None], 3, axis=0) * 7.0, list(JOINTS))


def positions_table(fps, frames, convention, gap=None):
    """A CSV of the canonical body swaying its right hand, Z-up in millimetres, named by `convention`."""
    t = np.arange(frames) / fps
    godot = np.repeat(rest_positions()[None], frames, axis=0)
    godot[:, JOINT_INDEX["RightHand"], 1] += 0.1 * np.sin(2 * np.pi * t)
    z_up = np.stack([godot[..., 0], -godot[..., 2], godot[..., 1]], axis=-1) * 1000.0
    header = ["time"] + [f"{convention[j]}_{a}" for j in JOINTS for a in "xyz"]
    rows = []
    for f in range(frames):
        cells = [f"{t[f]:.6f}"] + [f"{v:.4f}" for v in z_up[f].reshape(-1)]
        if gap and gap[0] <= f < gap[1]:
            i = 1 + 3 * JOINT_INDEX["RightHand"]
            cells[i:i + 3] = ["", "", "NaN"]
        rows.append(cells)
    return header, rows, godot


def test_csv_positions_with_xsens_names_in_millimetres_and_a_short_gap(tmp_path):
    header, rows, godot = positions_table(50, 100, MVN, gap=(40, 44))
    path = tmp_path / "take.csv"
    path.write_text("\n".join(",".join(r) for r in [header] + rows) + "\n")
    joints, valid, fps, report = load("positions", path)
    assert report["convention"] == "Xsens MVN" and report["scale_to_metres"] == 0.001 and report["up_axis"] == "+Z"
    assert fps == pytest.approx(50) and valid.all() and report["frames_interpolated"] == 4
    assert joints[:40] == pytest.approx(godot[:40], abs=1e-6)
    assert joints[40:44, JOINT_INDEX["RightHand"], 1] == pytest.approx(godot[40:44, JOINT_INDEX["RightHand"], 1], abs=0.005)


def test_tsv_with_a_long_gap_marks_frames_invalid_and_bad_cells_are_refused(tmp_path):
    header, rows, _ = positions_table(50, 100, {j: j for j in JOINTS}, gap=(20, 60))
    path = tmp_path / "take.tsv"
    path.write_text("\n".join("\t".join(r) for r in [header] + rows) + "\n")
    joints, valid, _, report = load("positions", path)
    assert not valid[20:60].any() and valid[:20].all() and valid[60:].all() and np.isnan(joints[20:60]).all()
    rows[5][7] = "1.2.3"
    path.write_text("\n".join("\t".join(r) for r in [header] + rows) + "\n")
    with pytest.raises(ValueError, match=r"take.tsv:7: column .* holds '1.2.3'"):
        load("positions", path)
    path.write_text("\t".join(header) + "\n" + "\t".join(rows[0][:-1]) + "\n")
    with pytest.raises(ValueError, match="fields"):
        load("positions", path)


def test_bvh_and_audio_make_a_take(tmp_path):
    bvh = tmp_path / "take.bvh"
    bvh.write_text(bvh_text([{"LeftLowerArm": (f * 2.0, 0, 0)} for f in range(60)]))
    meta = motion_take("bvh", bvh, write_tone(tmp_path / "take.wav", 2.0), tmp_path / "out", None)
    arrays, _ = load_take(tmp_path / "out")
    assert meta["fps"] == 30 and meta["frames"] == 60 and arrays["features"].shape == (60, len(meta["features"]))
    assert meta["source"]["adapter"]["convention"].startswith("canonical")
    assert arrays["joints"][0] == pytest.approx(rest_positions(), abs=1e-5)


def test_sarasua_layout(tmp_path):
    recording = tmp_path / "Exaggerated_Fast"
    recording.mkdir()
    header, rows, godot = positions_table(100, 200, MVN)
    (recording / "motion.csv").write_text("\n".join(",".join(r[1:]) for r in [header] + rows) + "\n")  # no time column
    write_tone(recording / "audio.wav", 2.0)
    (recording / "take.mid").write_bytes(b"MThd")
    assert recording_files(recording) == (recording / "motion.csv", recording / "audio.wav")
    assert takes_main(["sarasua", str(recording), "--out", str(tmp_path / "take")]) == 0
    arrays, meta = load_take(tmp_path / "take")
    assert meta["fps"] == 100 and meta["frames"] == 200
    assert arrays["joints"] == pytest.approx(godot.astype(np.float32), abs=1e-5)
    write_tone(recording / "second.wav", 1.0)
    with pytest.raises(ValueError, match="expected one audio file"):
        recording_files(recording)


def test_c3d_points_named_as_joints(tmp_path):
    c3d = pytest.importorskip("c3d", reason="the PyPI package c3d is not installed in this Python "
                                            "(the toolchain root's Debian Python has none; pip install c3d)")
    rest_mm = rest_positions() * 1000.0
    z_up = np.stack([rest_mm[:, 0], -rest_mm[:, 2], rest_mm[:, 1]], axis=-1)
    writer = c3d.Writer(point_rate=100.0)
    frames = []
    for f in range(20):
        points = np.zeros((len(JOINTS), 5), dtype=np.float32)
        points[:, :3] = z_up + [0.0, 0.0, 10.0 * f]
        if f == 7:
            points[JOINT_INDEX["Head"], 3] = -1.0  # not seen in this frame
        frames.append((points, np.zeros((0, 0), dtype=np.float32)))
    writer.add_frames(frames)
    writer.set_point_labels([MVN[j] for j in JOINTS])
    path = tmp_path / "take.c3d"
    with path.open("wb") as handle:
        writer.write(handle)
    joints, valid, fps, report = load("c3d", path)
    assert fps == pytest.approx(100) and valid.all() and report["frames_interpolated"] == 1
    assert joints[0] == pytest.approx(rest_positions(), abs=1e-3)
    assert joints[7, JOINT_INDEX["Head"]] == pytest.approx(rest_positions()[JOINT_INDEX["Head"]] + [0, 0.07, 0], abs=1e-3)
    path.write_bytes(path.read_bytes()[:600])
    with pytest.raises(ValueError, match="C3D"):
        load("c3d", path)


def test_c3d_converts_to_the_positions_csv_the_root_reads(tmp_path):
    c3d = pytest.importorskip("c3d", reason="the PyPI package c3d is not installed in this Python")
    from training.adapters.c3d_file import c3d_to_csv

    writer = c3d.Writer(point_rate=50.0)
    rest_mm = rest_positions() * 1000.0
    points = np.zeros((len(JOINTS), 5), dtype=np.float32)
    points[:, :3] = np.stack([rest_mm[:, 0], -rest_mm[:, 2], rest_mm[:, 1]], axis=-1)
    writer.add_frames([(points, np.zeros((0, 0), dtype=np.float32))] * 5)
    writer.set_point_labels(list(JOINTS))
    with (tmp_path / "take.c3d").open("wb") as handle:
        writer.write(handle)
    csv_path = c3d_to_csv(tmp_path / "take.c3d", tmp_path / "take.csv")
    from_csv = load("positions", csv_path)
    from_c3d = load("c3d", tmp_path / "take.c3d")
    assert from_csv[2] == pytest.approx(50.0) and from_csv[0] == pytest.approx(from_c3d[0], abs=1e-3)
