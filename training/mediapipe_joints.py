"""MediaPipe Pose's 33 world landmarks -> the 14 canonical joints, in Godot's axes.

Axes. MediaPipe's world landmarks are in metres with the origin between the hips and the camera's
axes: x to the image's right, y down, z away from the camera. Godot's are Y up, the character facing
+Z, its left +X. A performer facing the camera has their left on the image's right (+x) and faces the
camera (-z), so Godot = (x, -y, -z), a half turn about X (handedness kept). A performer filmed from
the side or at an angle is then turned about Y by one angle for the whole take (the median heading
of the hips and shoulders), so the canonical body faces +Z while every turn of the torso within the
take stays in the data.

Left and right. MediaPipe labels landmarks with the person's left and right as they appear in the
image, for a performer facing the camera. Two cases break that. A mirrored (selfie) video shows the
mirror image of the performer, which is itself a plausible body: it cannot be told from the pose, so
`mirrored_video=True` (`--mirrored`) negates X and swaps the labels back. A performer seen from
behind is often labelled as if facing the camera: the mapping checks that left, up and the direction
of the nose from the ears form a right-handed frame over the take and swaps the labels where they
do not, saying so in its report (`labels_swapped`).

Joints MediaPipe lacks, placed at the fractions the canonical rest pose (training.skeleton) gives them:
- Hips: midpoint of the two hip landmarks.
- Head: midpoint of the ears (the skull base sits between them; the nose only sets the facing).
- Neck: on the line from the shoulder centre (midpoint of the shoulders) to Head, 5/14 of the way up
  (rest pose: shoulder line 1.40 m, Neck 1.45 m, Head 1.54 m).
- Spine, Chest, UpperChest: on the straight line from Hips to Neck at 0.20, 0.44 and 0.68 (rest
  heights 1.05, 1.17, 1.29 m between 0.95 and 1.45); MediaPipe has no landmark on the spine.
- LeftShoulder/RightShoulder (clavicles): on the shoulder line, 3/17 of the way from the shoulder
  centre to the upper arm (rest: 0.03 m of 0.17 m from the midline).
- LeftUpperArm/LeftLowerArm/LeftHand: MediaPipe's shoulder, elbow and wrist; the same on the right.

Missing data. A landmark is missing where no pose was found or its visibility is below
`min_visibility`. Gaps of up to `max_gap` frames are filled by linear interpolation; frames in
longer gaps (and at the ends with no frame to interpolate from) are marked invalid and reported.
"""

import numpy as np

from .gaps import fill_gaps, runs
from .skeleton import JOINT_INDEX, JOINTS, heading_rotation, rest_positions

NOSE, LEFT_EAR, RIGHT_EAR = 0, 7, 8
LEFT_SHOULDER, RIGHT_SHOULDER, LEFT_ELBOW, RIGHT_ELBOW, LEFT_WRIST, RIGHT_WRIST = 11, 12, 13, 14, 15, 16
LEFT_HIP, RIGHT_HIP = 23, 24
USED_LANDMARKS = (NOSE, LEFT_EAR, RIGHT_EAR, LEFT_SHOULDER, RIGHT_SHOULDER, LEFT_ELBOW, RIGHT_ELBOW,
                  LEFT_WRIST, RIGHT_WRIST, LEFT_HIP, RIGHT_HIP)
LABEL_SWAP = np.arange(33)
for _left, _right in ((1, 4), (2, 5), (3, 6), (7, 8), (9, 10), (11, 12), (13, 14), (15, 16), (17, 18),
                      (19, 20), (21, 22), (23, 24), (25, 26), (27, 28), (29, 30), (31, 32)):
    LABEL_SWAP[_left], LABEL_SWAP[_right] = _right, _left


_REST = rest_positions()
_HEIGHT = {name: _REST[JOINT_INDEX[name], 1] for name in JOINTS}
SPINE_FRACTIONS = {name: (_HEIGHT[name] - _HEIGHT["Hips"]) / (_HEIGHT["Neck"] - _HEIGHT["Hips"])
                   for name in ("Spine", "Chest", "UpperChest")}
NECK_FRACTION = (_HEIGHT["Neck"] - _HEIGHT["LeftUpperArm"]) / (_HEIGHT["Head"] - _HEIGHT["LeftUpperArm"])
CLAVICLE_FRACTION = _REST[JOINT_INDEX["LeftShoulder"], 0] / _REST[JOINT_INDEX["LeftUpperArm"], 0]


def to_godot_axes(world):
    """MediaPipe world (x right, y down, z away from the camera) -> Godot (X left of a performer
    facing the camera, Y up, Z towards the camera)."""
    return np.asarray(world, dtype=np.float64) * np.array([1.0, -1.0, -1.0])


def labels_contradict_facing(landmarks):
    """True when the take's left/right labels and the nose's direction form a left-handed body frame.
    landmarks: (frames, 33, 3) in Godot axes, NaN-free on the frames used."""
    left = landmarks[:, LEFT_SHOULDER] - landmarks[:, RIGHT_SHOULDER] + landmarks[:, LEFT_HIP] - landmarks[:, RIGHT_HIP]
    up = (landmarks[:, LEFT_SHOULDER] + landmarks[:, RIGHT_SHOULDER] - landmarks[:, LEFT_HIP] - landmarks[:, RIGHT_HIP])
    facing = landmarks[:, NOSE] - 0.5 * (landmarks[:, LEFT_EAR] + landmarks[:, RIGHT_EAR])
    handedness = np.einsum("ij,ij->i", np.cross(left, up), facing)
    return bool(np.nanmedian(handedness) < 0)


def landmarks_to_joints(landmarks):
    """(frames, 33, 3) landmarks in Godot axes -> (frames, 14, 3) canonical joints."""
    p = landmarks
    hips = 0.5 * (p[:, LEFT_HIP] + p[:, RIGHT_HIP])
    head = 0.5 * (p[:, LEFT_EAR] + p[:, RIGHT_EAR])
    shoulder_centre = 0.5 * (p[:, LEFT_SHOULDER] + p[:, RIGHT_SHOULDER])
    neck = shoulder_centre + NECK_FRACTION * (head - shoulder_centre)
    joints = np.empty((len(p), len(JOINTS), 3))
    joints[:, JOINT_INDEX["Hips"]] = hips
    for name, fraction in SPINE_FRACTIONS.items():
        joints[:, JOINT_INDEX[name]] = hips + fraction * (neck - hips)
    joints[:, JOINT_INDEX["Neck"]] = neck
    joints[:, JOINT_INDEX["Head"]] = head
    for side, shoulder, elbow, wrist in (("Left", LEFT_SHOULDER, LEFT_ELBOW, LEFT_WRIST),
                                         ("Right", RIGHT_SHOULDER, RIGHT_ELBOW, RIGHT_WRIST)):
        joints[:, JOINT_INDEX[f"{side}Shoulder"]] = shoulder_centre + CLAVICLE_FRACTION * (p[:, shoulder] - shoulder_centre)
        joints[:, JOINT_INDEX[f"{side}UpperArm"]] = p[:, shoulder]
        joints[:, JOINT_INDEX[f"{side}LowerArm"]] = p[:, elbow]
        joints[:, JOINT_INDEX[f"{side}Hand"]] = p[:, wrist]
    return joints


def map_pose(world, visibility, min_visibility=0.3, max_gap=8, mirrored_video=False):
    """MediaPipe output -> (joints (frames, 14, 3) in Godot axes, valid (frames,) bool, report).

    world: (frames, 33, 3) MediaPipe world landmarks, NaN where no pose was found;
    visibility: (frames, 33)."""
    world = np.asarray(world, dtype=np.float64)
    visibility = np.asarray(visibility, dtype=np.float64)
    if world.ndim != 3 or world.shape[1:] != (33, 3) or visibility.shape != world.shape[:2]:
        raise ValueError(f"expected landmarks (frames, 33, 3) and visibility (frames, 33), got {world.shape} and {visibility.shape}")
    landmarks = to_godot_axes(world)
    if mirrored_video:
        landmarks = landmarks[:, LABEL_SWAP] * np.array([-1.0, 1.0, 1.0])
        visibility = visibility[:, LABEL_SWAP]
    missing = np.isnan(landmarks).any(axis=2) | ~(np.nan_to_num(visibility, nan=-1.0) >= min_visibility)
    frames_missing = missing[:, USED_LANDMARKS].any(axis=1)
    report = {"frames": len(world), "frames_without_pose": int(np.isnan(world).any(axis=(1, 2)).sum())}
    still_missing = np.zeros(len(world), dtype=bool)
    for landmark in USED_LANDMARKS:
        filled, gone = fill_gaps(landmarks[:, landmark], missing[:, landmark], max_gap)
        landmarks[:, landmark] = filled
        still_missing |= gone
    if still_missing.all():
        raise ValueError(f"no frame has all of the landmarks the mapping needs with visibility >= {min_visibility}")
    usable = landmarks[~still_missing]
    swapped = labels_contradict_facing(usable)
    if swapped:
        landmarks = landmarks[:, LABEL_SWAP]
    joints = landmarks_to_joints(landmarks)
    rotation = heading_rotation(joints[~still_missing])
    joints = joints @ rotation.T
    joints[still_missing] = np.nan
    report.update({
        "frames_interpolated": int((frames_missing & ~still_missing).sum()),
        "frames_invalid": int(still_missing.sum()),
        "long_gaps": [list(run) for run in runs(still_missing)],
        "mirrored_video": mirrored_video,
        "labels_swapped": swapped,
        "heading_turn_degrees": round(float(np.degrees(np.arctan2(rotation[0, 2], rotation[0, 0]))), 1),
        "visibility_mean": {name: round(float(np.nanmean(visibility[:, i])), 3) for name, i in
                            (("nose", NOSE), ("ears", [LEFT_EAR, RIGHT_EAR]), ("shoulders", [LEFT_SHOULDER, RIGHT_SHOULDER]),
                             ("elbows", [LEFT_ELBOW, RIGHT_ELBOW]), ("wrists", [LEFT_WRIST, RIGHT_WRIST]),
                             ("hips", [LEFT_HIP, RIGHT_HIP]))},
    })
    return joints.astype(np.float32), ~still_missing, report
