"""Files are written to a temporary name beside their destination and renamed into place, so a
failure never leaves a half-written file under the real name."""

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def replacing(path, suffix=""):
    """Yields a temporary path beside `path` (ending in `suffix`); renames it to `path` when the
    block ends without an exception, removes it otherwise."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(temporary)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def save_npy(path, array):
    import numpy as np  # lazily: the host-side driver runs without numpy

    with replacing(path, ".npy") as temporary:
        np.save(temporary, array)


def save_npz(path, **arrays):
    import numpy as np

    with replacing(path, ".npz") as temporary:
        np.savez_compressed(temporary, **arrays)


def write_json(path, data):
    with replacing(path, ".json") as temporary:
        temporary.write_text(json.dumps(data, indent=2) + "\n")
