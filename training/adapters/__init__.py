"""Adapters for motion users bring: each reads one file into named joint positions; this module
maps the names to the 14 canonical joints, brings the axes and units to Godot's and fills short gaps.

Names. A file's joints are matched, ignoring case and any namespace prefix ("mixamorig:Hips"),
against the conventions below, in order; the first one whose 14 names are all present is used.
Missing joints are an error that lists them.

Axes and units. Up is the axis (+/- X, Y or Z) along which Hips -> Head points on average, turned to
+Y without changing handedness (right-handed coordinates are assumed, as BVH, C3D and most mocap
exports use); the body is then turned about Y so it faces +Z (training.skeleton.heading_rotation).
The unit is read from the body's size: Hips -> Head of 0.3-1.2 is metres, x100 centimetres, x1000
millimetres (inches: give `scale`).
"""

import numpy as np

from ..gaps import fill_gaps
from ..skeleton import JOINT_INDEX, JOINTS, heading_rotation

# canonical name -> the name in each convention, in JOINTS order
CONVENTIONS = {
    "canonical (Godot SkeletonProfileHumanoid)": JOINTS,
    "Mixamo": ("Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
               "RightShoulder", "RightArm", "RightForeArm", "RightHand"),
    "CMU mocap BVH": ("Hips", "LowerBack", "Spine", "Spine1", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm",
                      "LeftHand", "RightShoulder", "RightArm", "RightForeArm", "RightHand"),
    "Xsens MVN": ("Pelvis", "L3", "T12", "T8", "Neck", "Head", "LeftShoulder", "LeftUpperArm", "LeftForeArm", "LeftHand",
                  "RightShoulder", "RightUpperArm", "RightForeArm", "RightHand"),
}
MAX_GAP_FRAMES = 8

# rotations taking the detected up axis (index, sign) to +Y, all proper (determinant +1)
_UP_TO_Y = {
    (1, 1): np.eye(3),
    (1, -1): np.diag([1.0, -1.0, -1.0]),
    (2, 1): np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]),
    (2, -1): np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]),
    (0, 1): np.array([[0, -1.0, 0], [1.0, 0, 0], [0, 0, 1.0]]),
    (0, -1): np.array([[0, 1.0, 0], [-1.0, 0, 0], [0, 0, 1.0]]),
}


def _key(name):
    return name.rsplit(":", 1)[-1].strip().lower()


def match_joints(names):
    """(convention, index into `names` of each canonical joint) for the first convention that fits."""
    by_key = {}
    for i, name in enumerate(names):
        by_key.setdefault(_key(name), i)
    best = None
    for convention, wanted in CONVENTIONS.items():
        missing = [w for w in wanted if _key(w) not in by_key]
        if not missing:
            return convention, [by_key[_key(w)] for w in wanted]
        if best is None or len(missing) < len(best[1]):
            best = (convention, missing)
    raise ValueError(f"the file's joints do not name the 14 canonical joints: closest convention {best[0]!r} lacks "
                     f"{', '.join(best[1])} (names found: {', '.join(names[:40])}{' ...' if len(names) > 40 else ''})")


def to_canonical(positions, names, scale=None):
    """positions (frames, joints, 3) named `names`, NaN where missing -> (joints (frames, 14, 3) in
    metres and Godot's axes facing +Z, valid (frames,), report)."""
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim != 3 or positions.shape[2] != 3 or positions.shape[1] != len(names) or len(positions) == 0:
        raise ValueError(f"expected positions (frames, {len(names)}, 3), got {positions.shape}")
    if np.isinf(positions).any():
        raise ValueError("positions contain infinity")
    convention, index = match_joints(list(names))
    joints = positions[:, index]
    missing = np.isnan(joints).any(axis=2)
    still_missing = np.zeros(len(joints), dtype=bool)
    for j in range(len(JOINTS)):
        joints[:, j], gone = fill_gaps(joints[:, j], missing[:, j], MAX_GAP_FRAMES)
        still_missing |= gone
    if still_missing.all():
        raise ValueError("no frame has all 14 joints")
    usable = joints[~still_missing]
    trunk = np.nanmean(usable[:, JOINT_INDEX["Head"]] - usable[:, JOINT_INDEX["Hips"]], axis=0)
    axis = int(np.argmax(np.abs(trunk)))
    up_rotation = _UP_TO_Y[(axis, int(np.sign(trunk[axis])))]
    length = float(np.linalg.norm(trunk))
    if scale is None:
        scale = next((s for s, (lo, hi) in ((1.0, (0.3, 1.2)), (0.01, (30, 120)), (0.001, (300, 1200))) if lo <= length <= hi), None)
        if scale is None:
            raise ValueError(f"cannot tell the unit: Hips -> Head is {length:.3g} (metres 0.3-1.2, cm 30-120, mm 300-1200); give a scale")
    joints = joints @ up_rotation.T * scale
    heading = heading_rotation(joints[~still_missing])
    joints = joints @ heading.T
    joints[still_missing] = np.nan
    return joints, ~still_missing, {
        "convention": convention, "up_axis": f"{'+' if trunk[axis] > 0 else '-'}{'XYZ'[axis]}", "scale_to_metres": scale,
        "heading_turn_degrees": round(float(np.degrees(np.arctan2(heading[0, 2], heading[0, 0]))), 1),
        "frames": len(joints), "frames_interpolated": int((missing.any(axis=1) & ~still_missing).sum()),
        "frames_invalid": int(still_missing.sum())}


def load(kind, path, fps=None, scale=None):
    """(joints (frames, 14, 3), valid, fps, report) from a motion file of `kind`: bvh, positions, c3d."""
    if kind == "bvh":
        from .bvh import read_bvh

        positions, names, fps = read_bvh(path)
    elif kind == "positions":
        from .positions import read_positions

        positions, names, fps = read_positions(path, fps)
    elif kind == "c3d":
        from .c3d_file import read_c3d

        positions, names, fps = read_c3d(path)
    else:
        raise ValueError(f"unknown motion kind {kind!r}")
    joints, valid, report = to_canonical(positions, names, scale)
    return joints, valid, fps, report
