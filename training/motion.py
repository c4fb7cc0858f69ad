"""Kinematic measures of joint trajectories shared by the model evaluation (training.evaluate) and the
music-coupling evaluation (training.coupling): positions are (frames, 14 joints x 3) in metres, in
the order of training.skeleton.JOINTS; Hips, the root, is left out of every average."""

import numpy as np

from .skeleton import JOINTS

MOVING = [i for i, name in enumerate(JOINTS) if name != "Hips"]


def moving_joints(positions):
    """(frames, 13, 3) float64: the joints that move relative to the root."""
    return np.asarray(positions, dtype=np.float64).reshape(len(positions), len(JOINTS), 3)[:, MOVING]


def mean_derivative(positions, fps, order):
    """Mean norm per joint and frame of the `order`-th finite difference, in metres / s^order."""
    return float(np.linalg.norm(np.diff(moving_joints(positions), n=order, axis=0), axis=-1).mean() * fps ** order)


def joint_speed(positions, fps):
    """Mean joint speed (m/s) of each frame step: (frames - 1,)."""
    return np.linalg.norm(np.diff(moving_joints(positions), axis=0), axis=-1).mean(axis=1) * fps


def frame_speed(positions, fps):
    """Mean joint speed (m/s) at each frame, by central differences (one-sided at the ends): (frames,),
    so that a still point of the motion falls on the frame where it happens."""
    return np.linalg.norm(np.gradient(moving_joints(positions), axis=0), axis=-1).mean(axis=1) * fps


def window_means(values, size, statistic=np.mean):
    """`statistic` of `values` over each whole window of `size` samples (a trailing part is dropped)."""
    values = np.asarray(values)
    return statistic(values[:len(values) // size * size].reshape(-1, size), axis=1)


def window_speeds(positions, fps, statistic=np.mean, window=1.0):
    """`statistic` of the mean joint speed over each whole window of `window` seconds."""
    return window_means(joint_speed(positions, fps), int(round(window * fps)), statistic)
