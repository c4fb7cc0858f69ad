"""Files (and folders of files) are written to a temporary name beside their destination and
renamed into place, so a failure never leaves a half-written file or a mixed folder under the
real name."""

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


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
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes it private
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


@contextmanager
def replacing_dir(path):
    """Yields an empty temporary folder beside `path`; it replaces `path` (and whatever was there)
    when the block ends without an exception and is removed otherwise."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        yield staging
        os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private
        if path.exists():
            shutil.rmtree(path)
        os.replace(staging, path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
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
