"""BVH: the hierarchy's offsets and channels, the motion's frames, forward kinematics to positions.

Each joint's transform is translate(OFFSET + its position channels) followed by its rotation
channels multiplied in the order listed (ZXY lists R = Rz Rx Ry, applied to column vectors); a
joint's position is the translation of its parent's global transform times its own.
"""

from pathlib import Path

import numpy as np

AXES = {"X": 0, "Y": 1, "Z": 2}


class BvhError(ValueError):
    pass


def _rotation(axis, degrees):
    """(frames, 3, 3) rotations about `axis` by `degrees` (frames,)."""
    r = np.radians(degrees)
    c, s = np.cos(r), np.sin(r)
    m = np.zeros(r.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[:, axis, axis] = 1.0
    m[:, i, i], m[:, i, j], m[:, j, i], m[:, j, j] = c, -s, s, c
    return m


def parse_bvh(text, source="BVH"):
    """(joints [(name, parent, offset, channels)], motion (frames, channels), frame_time)."""
    tokens = text.split()
    pos = 0

    def take(expected=None):
        nonlocal pos
        if pos >= len(tokens):
            raise BvhError(f"{source}: ends early" + (f", expected {expected!r}" if expected else ""))
        token = tokens[pos]
        pos += 1
        if expected is not None and token.upper() != expected.upper():
            raise BvhError(f"{source}: expected {expected!r}, found {token!r}")
        return token

    def number():
        token = take()
        try:
            return float(token)
        except ValueError:
            raise BvhError(f"{source}: expected a number, found {token!r}") from None

    joints = []
    take("HIERARCHY")
    stack = []
    keyword = take("ROOT")
    while True:
        if keyword.upper() in ("ROOT", "JOINT"):
            name = take()
            take("{")
            take("OFFSET")
            offset = (number(), number(), number())
            take("CHANNELS")
            count = number()
            channels = [take() for _ in range(int(count))]
            for channel in channels:
                if channel[0].upper() not in AXES or channel[1:].lower() not in ("position", "rotation"):
                    raise BvhError(f"{source}: unknown channel {channel!r} of joint {name!r}")
            joints.append((name, stack[-1] if stack else -1, offset, channels))
            stack.append(len(joints) - 1)
        elif keyword.upper() == "END":
            take("Site")
            take("{")
            take("OFFSET")
            number(), number(), number()
            take("}")
        elif keyword == "}":
            if not stack:
                raise BvhError(f"{source}: unbalanced '}}'")
            stack.pop()
            if not stack:
                break
        else:
            raise BvhError(f"{source}: unexpected {keyword!r} in the hierarchy")
        keyword = take()
    take("MOTION")
    take("Frames:")
    frames = number()
    take("Frame")
    take("Time:")
    frame_time = number()
    if frames != int(frames) or frames < 1 or not frame_time > 0:
        raise BvhError(f"{source}: bad frame count {frames} or frame time {frame_time}")
    width = sum(len(c) for *_, c in joints)
    values = tokens[pos:]
    if len(values) != int(frames) * width:
        raise BvhError(f"{source}: MOTION has {len(values)} values, {int(frames)} frames of {width} channels need "
                       f"{int(frames) * width} (truncated or corrupt)")
    try:
        motion = np.array(values, dtype=np.float64).reshape(int(frames), width)
    except ValueError:
        raise BvhError(f"{source}: MOTION holds a value that is not a number") from None
    if not np.isfinite(motion).all():
        raise BvhError(f"{source}: MOTION holds NaN or infinity")
    return joints, motion, frame_time


def forward_kinematics(joints, motion):
    """(frames, joints, 3) global joint positions."""
    frames = len(motion)
    globals_ = []
    column = 0
    positions = np.zeros((frames, len(joints), 3))
    for index, (_, parent, offset, channels) in enumerate(joints):
        translation = np.tile(np.asarray(offset, dtype=np.float64), (frames, 1))
        rotation = np.tile(np.eye(3), (frames, 1, 1))
        for channel in channels:
            axis, values = AXES[channel[0].upper()], motion[:, column]
            column += 1
            if channel[1:].lower() == "position":
                translation[:, axis] += values
            else:
                rotation = rotation @ _rotation(axis, values)
        if parent < 0:
            world_rotation, world_position = rotation, translation
        else:
            parent_rotation, parent_position = globals_[parent]
            world_position = parent_position + np.einsum("fij,fj->fi", parent_rotation, translation)
            world_rotation = parent_rotation @ rotation
        globals_.append((world_rotation, world_position))
        positions[:, index] = world_position
    return positions


def read_bvh(path):
    """(positions (frames, joints, 3), joint names, fps) of a BVH file."""
    path = Path(path)
    joints, motion, frame_time = parse_bvh(path.read_text(errors="replace"), str(path))
    return forward_kinematics(joints, motion), [name for name, *_ in joints], 1.0 / frame_time
