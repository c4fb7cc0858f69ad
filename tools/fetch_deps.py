#!/usr/bin/env python3
"""Fetches the build's pinned third-party packages: the Zig toolchain, aubio's sources and
onnxruntime's official libraries, each from its package registry through pip, checked against its
sha256 and unpacked into a cache outside the repository (never committed; see ASSETS.md).

    python3 tools/fetch_deps.py [NAME...]   fetch (all by default) and print each unpacked folder

SConstruct imports it and calls fetch(NAME). The cache is $CADENZA_DEPS, else
$XDG_CACHE_HOME/cadenza-deps, else ~/.cache/cadenza-deps; a package already there is not fetched
again, so builds work offline once it is filled.
"""
import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Package:
    requirement: str  # pip's name==version
    file: str  # what pip downloads
    sha256: str
    platform: str = ""  # a wheel's platform tag; empty for a source distribution
    python: str = "3.12"  # the Python version a platform wheel is for

    def pip_arguments(self):
        if not self.platform:
            # A source distribution: pip prepares its metadata, so without build isolation, which
            # would try to install aubio's build requirements.
            return ["--no-binary", ":all:", "--no-build-isolation"]
        return ["--only-binary", ":all:", "--platform", self.platform, "--python-version", self.python]


ONNXRUNTIME = "onnxruntime==1.23.2"
PACKAGES = {
    # Zig 0.17.1: clang/lld with libc++, glibc stubs per version, MinGW-w64 and macOS SDK stubs.
    "zig": Package(
        "ziglang==0.17.1",
        "ziglang-0.17.1-py3-none-manylinux_2_12_x86_64.manylinux2010_x86_64.musllinux_1_1_x86_64.whl",
        "ea6cc5d87b033cf0aedfbc8f9549a908cae6c50ac31f1698188fa48a74524b54",
        platform="manylinux_2_12_x86_64",
    ),
    # aubio 0.4.9's source distribution: the whole C library under aubio-0.4.9/src.
    "aubio": Package(
        "aubio==0.4.9", "aubio-0.4.9.tar.gz", "df1244f6c4cf5bea382c8c2d35aa43bc31f4cf631fe325ae3992c219546a4202"
    ),
    # onnxruntime's official CPU libraries, under onnxruntime/capi/ in each wheel.
    "onnxruntime-linux-x86_64": Package(
        ONNXRUNTIME,
        "onnxruntime-1.23.2-cp312-cp312-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl",
        "0f9b4ae77f8e3c9bee50c27bc1beede83f786fe1d52e99ac85aa8d65a01e9b77",
        platform="manylinux_2_28_x86_64",
    ),
    "onnxruntime-windows-x86_64": Package(
        ONNXRUNTIME,
        "onnxruntime-1.23.2-cp312-cp312-win_amd64.whl",
        "25de5214923ce941a3523739d34a520aac30f21e631de53bba9174dc9c004435",
        platform="win_amd64",
    ),
    "onnxruntime-macos-arm64": Package(
        ONNXRUNTIME,
        "onnxruntime-1.23.2-cp312-cp312-macosx_13_0_arm64.whl",
        "b8f029a6b98d3cf5be564d52802bb50a8489ab73409fa9db0bf583eabb7c2321",
        platform="macosx_13_0_arm64",
    ),
    "onnxruntime-macos-x86_64": Package(
        ONNXRUNTIME,
        "onnxruntime-1.23.2-cp312-cp312-macosx_13_0_x86_64.whl",
        "218295a8acae83905f6f1aed8cacb8e3eb3bd7513a13fe4ba3b2664a19fc4a6b",
        platform="macosx_13_0_x86_64",
    ),
}


class FetchError(Exception):
    pass


def cache_dir():
    if os.environ.get("CADENZA_DEPS"):
        return Path(os.environ["CADENZA_DEPS"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "cadenza-deps"


def sha256_of(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def download(package, into):
    """The package's file in `into`, fetched by pip unless a copy with the right checksum is there."""
    path = into / package.file
    if path.exists() and sha256_of(path) == package.sha256:
        return path
    with tempfile.TemporaryDirectory(dir=into) as scratch:
        command = [sys.executable, "-m", "pip", "download", "--no-deps", "--quiet", "--dest", scratch,
                   *package.pip_arguments(), package.requirement]
        result = subprocess.run(command, capture_output=True, text=True)
        fetched = Path(scratch) / package.file
        if result.returncode != 0 or not fetched.exists():
            raise FetchError(f"pip could not download {package.file} ({package.requirement}):\n"
                             f"{result.stdout}{result.stderr}".rstrip())
        actual = sha256_of(fetched)
        if actual != package.sha256:
            raise FetchError(f"{package.file}: sha256 {actual}, expected {package.sha256}; not used")
        os.replace(fetched, path)
    return path


def unpack(archive, destination):
    if archive.name.endswith(".tar.gz"):
        with tarfile.open(archive) as tar:
            tar.extractall(destination, filter="data")
        return
    with zipfile.ZipFile(archive) as wheel:
        for info in wheel.infolist():
            target = Path(wheel.extract(info, destination))
            mode = info.external_attr >> 16
            if mode & 0o111:  # zip keeps the executable bits in the upper attribute bits
                target.chmod(target.stat().st_mode | 0o111)


def fetch(name):
    """The folder the named package is unpacked in, fetching and unpacking it first if needed."""
    if name not in PACKAGES:
        raise FetchError(f"unknown package {name!r}; known: {', '.join(PACKAGES)}")
    package = PACKAGES[name]
    root = cache_dir()
    root.mkdir(parents=True, exist_ok=True)
    unpacked = root / f"{name}-{package.sha256[:16]}"
    if unpacked.is_dir():
        return unpacked
    with open(root / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # builds in several worktrees share the cache
        if unpacked.is_dir():
            return unpacked
        archive = download(package, root)
        partial = Path(tempfile.mkdtemp(prefix=f"{name}.", dir=root))
        try:
            unpack(archive, partial)
            os.rename(partial, unpacked)  # complete or absent, never half-unpacked
        finally:
            shutil.rmtree(partial, ignore_errors=True)
    return unpacked


def main(names):
    try:
        for name in names or PACKAGES:
            print(fetch(name))
    except FetchError as error:
        print(f"fetch_deps: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
