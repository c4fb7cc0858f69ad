"""Gaps in frame data: runs of missing frames, and filling the short ones."""

import numpy as np


def runs(mask):
    """[(start, end)] of each run of True in `mask`."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist()))


def fill_gaps(values, missing, max_gap):
    """Linear interpolation over runs of `missing` frames no longer than `max_gap` that have a
    present frame on both sides. values: (frames, ...); missing: (frames,) bool. Returns the filled
    copy and the mask of frames still missing."""
    values = np.array(values, dtype=np.float64)
    still_missing = missing.copy()
    frames = len(missing)
    for start, end in runs(missing):
        if start > 0 and end < frames and end - start <= max_gap:
            t = (np.arange(start, end) - (start - 1)) / (end - (start - 1))
            shape = (-1,) + (1,) * (values.ndim - 1)
            values[start:end] = values[start - 1] + (values[end] - values[start - 1]) * t.reshape(shape)
            still_missing[start:end] = False
    return values, still_missing
