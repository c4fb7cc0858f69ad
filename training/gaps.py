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
    i = 0
    while i < frames:
        if not missing[i]:
            i += 1
            continue
        end = i
        while end < frames and missing[end]:
            end += 1
        if i > 0 and end < frames and end - i <= max_gap:
            t = (np.arange(i, end) - (i - 1)) / (end - (i - 1))
            shape = (-1,) + (1,) * (values.ndim - 1)
            values[i:end] = values[i - 1] + (values[end] - values[i - 1]) * t.reshape(shape)
            still_missing[i:end] = False
        i = end
    return values, still_missing
