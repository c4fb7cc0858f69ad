#!/usr/bin/env python3
"""The crowd benchmark (tools/benchmark_performers.gd) on Cadenza's release library.

    tools/cadenza exec python3 tools/benchmark_performers.py [--counts 1,10,100,1000] [--frames 600]
        [--repeats 3] [--kinds bare,look_at,copy_transform,cadenza,cadenza_model] [--target template_debug]
        [--library OTHER.so]

Godot's editor binary loads an extension's debug library; what a shipped game runs is the release
one. This builds the release library, makes a scratch project under build/benchmark/ whose
.gdextension gives that library for every build of Godot (the addon's models and
onnxruntime beside it, as in the addon), and runs the benchmark there, which prints the library it
loaded, and then times the node's bake of a piece (the demo's by default), without and with the
model. Prints figures; asserts nothing. For a profile, the debug library (-O2, with symbols) under
the host's perf, its report reading the toolchain root's libraries (docs/BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ADDON = REPO / "godot_project" / "addons" / "cadenza"
PROJECT = REPO / "build" / "benchmark" / "project"
LIBRARY = "libcadenza.linux.{target}.x86_64.so"
ONNXRUNTIME = "libonnxruntime.so.1.23.2"
EXTENSION = """[configuration]

entry_symbol = "cadenza_library_init"
compatibility_minimum = "4.6"
reloadable = false

[libraries]

linux.debug.x86_64 = "res://addons/cadenza/bin/{library}"
linux.release.x86_64 = "res://addons/cadenza/bin/{library}"

[dependencies]

linux.debug.x86_64 = {{"res://addons/cadenza/bin/{onnxruntime}": ""}}
linux.release.x86_64 = {{"res://addons/cadenza/bin/{onnxruntime}": ""}}
"""


def make_project(library: Path) -> None:
    """The scratch project, made anew: the library, onnxruntime and the models."""
    shutil.rmtree(PROJECT, ignore_errors=True)
    addon = PROJECT / "addons" / "cadenza"
    (addon / "bin").mkdir(parents=True)
    shutil.copy2(library, addon / "bin" / library.name)
    shutil.copy2(ADDON / "bin" / ONNXRUNTIME, addon / "bin" / ONNXRUNTIME)
    shutil.copytree(ADDON / "models", addon / "models")
    (addon / "cadenza.gdextension").write_text(EXTENSION.format(library=library.name, onnxruntime=ONNXRUNTIME))
    (PROJECT / ".godot").mkdir()
    (PROJECT / ".godot" / "extension_list.cfg").write_text("res://addons/cadenza/cadenza.gdextension\n")
    (PROJECT / "project.godot").write_text('config_version=5\n\n[application]\n\nconfig/name="Cadenza benchmark"\n')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--counts", default="1,10,100,1000")
    parser.add_argument("--frames", default="600")
    parser.add_argument("--repeats", default="3")
    parser.add_argument("--library", type=Path,
                        help="another build of the extension's library to run instead (say, an earlier release's)")
    parser.add_argument("--bake", default=str(REPO / "godot_project" / "demo" / "music" / "traumerei.wav"),
                        help="a WAV file to time the bake of (the demo's piece by default); none: no bake")
    parser.add_argument("--kinds", default="bare,look_at,copy_transform,cadenza,cadenza_model",
                        help="which runs: bare, look_at, copy_transform, cadenza, cadenza_model (a profile of one)")
    parser.add_argument("--target", choices=("template_release", "template_debug"), default="template_release",
                        help="template_debug: the debug library (-O2 with symbols, for perf report)")
    args = parser.parse_args()
    library = args.library
    if library is None:
        library = ADDON / "bin" / LIBRARY.format(target=args.target)
        subprocess.run(["scons", "-C", str(REPO), "-Q", "-j2", f"target={args.target}",
                        str(library.relative_to(REPO))], check=True, stdout=subprocess.DEVNULL)
    make_project(library.resolve())
    script = os.path.relpath(REPO / "tools" / "benchmark_performers.gd", PROJECT)
    command = [os.environ.get("GODOT", "godot"), "--headless", "--audio-driver", "Dummy", "--path", str(PROJECT),
               "-s", script, "--", "--counts", args.counts, "--frames", args.frames, "--repeats", args.repeats, "--kinds", args.kinds]
    if args.bake != "none":
        command += ["--bake", str(Path(args.bake).resolve())]
    return subprocess.run(command).returncode


if __name__ == "__main__":
    sys.exit(main())
