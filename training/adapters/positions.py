"""CSV/TSV joint positions: one row per frame, three columns per joint.

Columns are named JOINT_x, JOINT_y, JOINT_z (also "JOINT.x", "JOINT x", "JOINT:X", "JOINT X"; any
case). An optional "time" (seconds) or "frame" column may come first; with "time" the frame rate is
read from it, otherwise it must be given. Empty cells and "NaN" are missing values (short gaps are
interpolated, long ones make frames invalid). Tab-separated when the file ends in .tsv or its header
has tabs, comma-separated otherwise. Joint names are matched as training.adapters says.
"""

import csv
import re
from pathlib import Path

import numpy as np

COLUMN = re.compile(r"^(?P<joint>.+?)[\s._:-]+(?P<axis>[xyz])$", re.IGNORECASE)


def read_positions(path, fps=None):
    """(positions (frames, joints, 3), joint names, fps)."""
    path = Path(path)
    text = path.read_text(errors="replace")
    lines = [line for line in text.splitlines() if line.strip()]
    if len(lines) < 2:
        raise ValueError(f"{path}: needs a header row and at least one frame")
    delimiter = "\t" if path.suffix.lower() == ".tsv" or "\t" in lines[0] else ","
    rows = list(csv.reader(lines, delimiter=delimiter))
    header = [h.strip() for h in rows[0]]
    time_column = next((i for i, h in enumerate(header) if h.lower() in ("time", "time_s", "seconds")), None)
    columns = {}
    for i, name in enumerate(header):
        match = COLUMN.match(name)
        if match:
            columns.setdefault(match["joint"], {})[match["axis"].lower()] = i
    names = [joint for joint, axes in columns.items() if set(axes) == {"x", "y", "z"}]
    if not names:
        raise ValueError(f"{path}: no JOINT_x/_y/_z column triples in the header {header[:12]}")
    values = np.full((len(rows) - 1, len(header)), np.nan)
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{r}: {len(row)} fields, the header has {len(header)}")
        for c, cell in enumerate(row):
            cell = cell.strip()
            if cell and cell.lower() != "nan":
                try:
                    values[r - 2, c] = float(cell)
                except ValueError:
                    raise ValueError(f"{path}:{r}: column {header[c]!r} holds {cell!r}, not a number") from None
    if fps is None:
        if time_column is None:
            raise ValueError(f"{path}: no time column, so the frame rate must be given (--fps)")
        steps = np.diff(values[:, time_column])
        if len(steps) == 0 or not (steps > 0).all():
            raise ValueError(f"{path}: the time column does not increase")
        fps = 1.0 / float(np.median(steps))
    positions = np.stack([values[:, [columns[n][a] for a in "xyz"]] for n in names], axis=1)
    return positions, names, float(fps)
