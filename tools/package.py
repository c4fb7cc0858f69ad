#!/usr/bin/env python3
"""Builds the addon for every platform and build the .gdextension names, checks every binary
(tools/check_binaries.py) and writes build/package/cadenza-VERSION.zip in the Asset Library layout:

    addons/cadenza/   the .gdextension, plugin, presets, icons, bin/ (each platform's library and
                      onnxruntime), models/default.onnx, examples/ (a scene that plays out of the
                      box, with the music the build renders for it), README.md, LICENSE, ASSETS.md

VERSION is plugin.cfg's `version`. The zip is written beside its final name and renamed into place
only when complete and checked, so it is never half-written; the same sources give the same bytes.
Run it through the entry point, which provisions the toolchain: `tools/cadenza package`.
"""

import configparser
import os
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
ADDON = REPO / "godot_project" / "addons" / "cadenza"
GDEXTENSION = ADDON / "cadenza.gdextension"
OUT = REPO / "build" / "package"
# Beside the addon's own files: the project's licence and provenance record.
FROM_REPOSITORY = {"LICENSE": REPO / "LICENSE", "ASSETS.md": REPO / "ASSETS.md"}
# What the build makes into the addon besides the libraries (git-ignored, so only a build has them).
GENERATED = [ADDON / "examples" / "music" / "traumerei_opening.wav"]
# Editor state Godot writes into a project, never shipped.
SKIPPED_SUFFIXES = {".import", ".tmp"}
ZIP_TIME = (2020, 1, 1, 0, 0, 0)  # fixed, so the archive depends only on its contents

sys.path.insert(0, str(Path(__file__).resolve().parent))
import check_binaries  # noqa: E402


class PackageError(Exception):
    pass


def version():
    config = configparser.ConfigParser()
    config.read(ADDON / "plugin.cfg")
    value = config.get("plugin", "version", fallback="").strip('"')
    if not re.fullmatch(r"[0-9]+(\.[0-9]+)*", value):
        raise PackageError(f"plugin.cfg: version {value!r} is not a dotted number")
    return value


def binaries_by_build():
    """{(platform, target): [bin/ files]}: each .gdextension entry's library and dependencies."""
    text = GDEXTENSION.read_text()
    builds = {}
    for section in ("libraries", "dependencies"):
        body = re.search(rf"^\[{section}\]\n(.*?)(?=^\[|\Z)", text, re.M | re.S)
        for key, value in re.findall(r"^([a-z0-9_.]+)\s*=\s*(.+)$", body[1] if body else "", re.M):
            platform, build = key.split(".")[:2]
            target = {"debug": "template_debug", "release": "template_release"}[build]
            paths = re.findall(r'"res://addons/cadenza/([^"]+)"', value)
            builds.setdefault((platform, target), []).extend(ADDON / p for p in paths)
    if not builds:
        raise PackageError(f"{GDEXTENSION}: names no libraries")
    return builds


def build(builds):
    jobs = f"-j{min(os.cpu_count() or 2, 2)}"
    for (platform, target), files in sorted(builds.items()):
        print(f"package: building {platform} {target}", flush=True)
        command = ["scons", "-C", str(REPO), "-Q", jobs, f"platform={platform}", f"target={target}",
                   *(str(f.relative_to(REPO)) for f in files)]
        if subprocess.run(command).returncode != 0:
            raise PackageError(f"the {platform} {target} build failed: {' '.join(command)}")
    print("package: building the example's music", flush=True)
    command = ["scons", "-C", str(REPO), "-Q", jobs, *(str(f.relative_to(REPO)) for f in GENERATED)]
    if subprocess.run(command).returncode != 0:
        raise PackageError(f"the example's music failed to render: {' '.join(command)}")


def contents(builds):
    """{path in the zip: file on disk}."""
    shipped_binaries = {f for files in builds.values() for f in files}
    files = {}
    for path in sorted(ADDON.rglob("*")):
        relative = path.relative_to(ADDON)
        if path.is_dir() or path.suffix in SKIPPED_SUFFIXES:
            continue
        if relative.parts[0] == "bin" and path not in shipped_binaries:
            continue  # only what the .gdextension names; not another build's leftovers
        files[f"addons/cadenza/{relative.as_posix()}"] = path
    for name, source in FROM_REPOSITORY.items():
        files[f"addons/cadenza/{name}"] = source
    missing = sorted(str(p.relative_to(REPO)) for p in [*shipped_binaries, *GENERATED] if not p.is_file())
    missing += sorted(str(p) for p in files.values() if not p.is_file())
    if missing:
        raise PackageError("missing from the build: " + ", ".join(missing))
    return files


def write_zip(files, destination):
    """Writes the zip beside `destination`, checks it, then renames it into place."""
    destination.parent.mkdir(parents=True, exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=f".{destination.name}.", suffix=".partial", dir=destination.parent)
    os.close(handle)
    try:
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as archive:
            for name, source in sorted(files.items()):
                info = zipfile.ZipInfo(name, ZIP_TIME)
                info.external_attr = 0o644 << 16
                info.compress_type = zipfile.ZIP_DEFLATED
                archive.writestr(info, source.read_bytes())
        code = check_binaries.main([partial])
        if code != 0:
            raise PackageError("the binaries fail tools/check_binaries.py (above); no package written")
        os.chmod(partial, 0o644)  # mkstemp's file is private; the package is not
        os.replace(partial, destination)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)


def main():
    try:
        builds = binaries_by_build()
        build(builds)
        destination = OUT / f"cadenza-{version()}.zip"
        files = contents(builds)
        write_zip(files, destination)
    except PackageError as error:
        print(f"package: {error}", file=sys.stderr)
        return 1
    print(f"package: {destination.relative_to(REPO)} ({len(files)} files, {destination.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
