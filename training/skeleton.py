"""The 14 canonical joints of gdextension/core/body/canonical_body.cpp, for Python.

Conventions are the engine's: metres, Godot's axes (Y up), the character faces +Z and its left is +X.
tests/python/test_training_skeleton.py checks this table against the C++ one.
"""

import numpy as np

# name, parent index, rest offset from the parent (metres, adult of REFERENCE_HEIGHT in a T-pose)
JOINT_TABLE = (
    ("Hips", -1, (0.0, 0.95, 0.0)),
    ("Spine", 0, (0.0, 0.10, 0.0)),
    ("Chest", 1, (0.0, 0.12, 0.0)),
    ("UpperChest", 2, (0.0, 0.12, 0.0)),
    ("Neck", 3, (0.0, 0.16, 0.0)),
    ("Head", 4, (0.0, 0.09, 0.0)),
    ("LeftShoulder", 3, (0.03, 0.11, 0.0)),
    ("LeftUpperArm", 6, (0.14, 0.0, 0.0)),
    ("LeftLowerArm", 7, (0.28, 0.0, 0.0)),
    ("LeftHand", 8, (0.25, 0.0, 0.0)),
    ("RightShoulder", 3, (-0.03, 0.11, 0.0)),
    ("RightUpperArm", 10, (-0.14, 0.0, 0.0)),
    ("RightLowerArm", 11, (-0.28, 0.0, 0.0)),
    ("RightHand", 12, (-0.25, 0.0, 0.0)),
)
REFERENCE_HEIGHT = 1.75

JOINTS = tuple(name for name, _, _ in JOINT_TABLE)
JOINT_INDEX = {name: i for i, name in enumerate(JOINTS)}
COORDINATE_NAMES = tuple(f"{name}.{axis}" for name in JOINTS for axis in "xyz")


def _mirror_partner(name):
    for a, b in (("Left", "Right"), ("Right", "Left")):
        if name.startswith(a):
            return b + name[len(a):]
    return name


# MIRROR[i] is the joint that joint i becomes in the mirror image (Left* <-> Right*).
MIRROR = np.array([JOINT_INDEX[_mirror_partner(name)] for name in JOINTS])


def rest_positions(height=REFERENCE_HEIGHT):
    """(14, 3) rest positions in skeleton space of a body `height` metres tall."""
    positions = np.zeros((len(JOINTS), 3))
    for i, (_, parent, offset) in enumerate(JOINT_TABLE):
        positions[i] = np.asarray(offset) + (positions[parent] if parent >= 0 else 0.0)
    return positions * (height / REFERENCE_HEIGHT)


def mirror_left_right(joints):
    """Mirror image of poses (..., 14, 3) in the character's sagittal plane: Left* and Right* swap
    and X (the character's left) is negated."""
    mirrored = np.asarray(joints)[..., MIRROR, :]  # fancy indexing copies
    mirrored[..., 0] *= -1.0
    return mirrored


def heading_rotation(joints):
    """Rotation about Y (3x3) that turns the take's median left direction (from the right upper arm
    to the left one, in the ground plane) to +X, so the body faces +Z. joints: (frames, 14, 3)."""
    left = (joints[:, JOINT_INDEX["LeftUpperArm"]] - joints[:, JOINT_INDEX["RightUpperArm"]]) * np.array([1.0, 0.0, 1.0])
    left = np.nanmedian(left / np.linalg.norm(left, axis=-1, keepdims=True), axis=0)
    angle = np.arctan2(left[2], left[0])  # from +X towards +Z
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
