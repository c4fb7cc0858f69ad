"""C3D point data through the PyPI package `c3d`. Points are read with their labels, which must
name joints (a solved skeleton's joint centres), not raw markers; points with a negative residual
are missing.

The toolchain root's Debian Python has no package for `c3d`, so training.dataset installs it into
the host's pose venv and converts the C3D file there to a positions CSV (training.adapters.positions)
that the root reads:

    python -m training.adapters.c3d_file TAKE.c3d OUT.csv
"""

import argparse
import struct
import sys
from pathlib import Path

import numpy as np


def read_c3d(path):
    """(positions (frames, points, 3), point labels, fps)."""
    try:
        import c3d
    except ImportError:
        raise RuntimeError("reading C3D needs the PyPI package c3d (pip install c3d); the toolchain root's "
                           "Debian Python has no package for it") from None
    path = Path(path)
    with path.open("rb") as handle:
        try:
            reader = c3d.Reader(handle)
            labels = [label.strip() for label in reader.point_labels]
            frames = [points[:, :4].copy() for _, points, _ in reader.read_frames()]
        except (ValueError, AssertionError, EOFError, IndexError, KeyError, struct.error) as error:
            raise ValueError(f"{path}: not a readable C3D file ({error})") from None
        rate = float(reader.point_rate)
    if not frames:
        raise ValueError(f"{path}: no frames")
    points = np.asarray(frames)
    positions = points[:, :, :3]
    positions[points[:, :, 3] < 0] = np.nan
    return positions, labels, rate


def c3d_to_csv(path, out):
    """Writes the C3D file's points as a positions CSV with a time column."""
    from ..atomic import replacing

    positions, labels, rate = read_c3d(path)
    header = ["time"] + [f"{label}_{axis}" for label in labels for axis in "xyz"]
    with replacing(out, ".csv") as temporary:
        with temporary.open("w") as handle:
            handle.write(",".join(header) + "\n")
            for frame, points in enumerate(positions):
                cells = [f"{frame / rate:.6f}"] + ["" if np.isnan(v) else f"{v:.6g}" for v in points.reshape(-1)]
                handle.write(",".join(cells) + "\n")
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description="C3D points -> a positions CSV")
    parser.add_argument("c3d", type=Path)
    parser.add_argument("out", type=Path)
    args = parser.parse_args(argv)
    c3d_to_csv(args.c3d, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
