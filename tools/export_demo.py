#!/usr/bin/env python3
"""Exports the demo as a standalone Linux build in build/export/: the game (cadenza-demo.x86_64 and
its .pck), the portable extension and onnxruntime's official library beside it. Run it through the
entry point, which provisions the toolchain: `tools/cadenza export`.

    python3 tools/export_demo.py [--out DIR] [--debug]

Godot copies onnxruntime through the [dependencies] section of cadenza.gdextension; the extension
opens it from its own folder (gdextension/core/model/onnxruntime_library.h), so the game needs no
launcher and no LD_LIBRARY_PATH. The extension needs only glibc 2.28; the export template is
Debian sid's (no registry has Godot's official templates), which needs sid's own libraries, so this
export runs inside the toolchain root (see docs/DEVELOPING.md).
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PROJECT = REPO / "godot_project"
BIN = PROJECT / "addons" / "cadenza" / "bin"
GODOT = os.environ.get("GODOT", "godot")
NAME = "cadenza-demo.x86_64"


def template(debug):
    """The export template Godot will use (tools/cadenza links Debian's where Godot looks)."""
    version = re.match(r"\d+\.\d+(\.\d+)?\.[a-z]+",
                       subprocess.check_output([GODOT, "--headless", "--version"], text=True).strip())[0]
    name = "linux_debug.x86_64" if debug else "linux_release.x86_64"
    return Path.home() / ".local/share/godot/export_templates" / version / name


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "build" / "export", help="folder (default build/export)")
    parser.add_argument("--debug", action="store_true", help="the debug variant and template instead of release")
    args = parser.parse_args(argv)
    target = "template_debug" if args.debug else "template_release"
    subprocess.run(["scons", "-C", str(REPO), "-Q", f"-j{os.cpu_count() or 2}", f"target={target}",
                    str(BIN.relative_to(REPO) / f"libcadenza.linux.{target}.x86_64.so"),
                    str(BIN.relative_to(REPO) / "libonnxruntime.so.1.23.2"),
                    "godot_project/.godot/extension_list.cfg"], check=True)
    godot_template = template(args.debug)
    if not godot_template.exists():
        sys.exit(f"export_demo: no export template at {godot_template} (tools/cadenza provision links Debian's)")

    out = args.out.resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    mode = "--export-debug" if args.debug else "--export-release"
    proc = subprocess.run([GODOT, "--headless", "--path", str(PROJECT), mode, "Linux", str(out / NAME)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    problems = [line for line in proc.stdout.splitlines() if re.match(r"(SCRIPT )?(ERROR|WARNING):", line)]
    if proc.returncode != 0 or problems or not (out / NAME).exists():
        sys.stdout.write(proc.stdout)
        sys.exit(f"export_demo: the export failed (exit {proc.returncode})")
    size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    print(f"export_demo: {out}, {size / 1e6:.0f} MB in all")
    print(f"run it:  {out / NAME}   (options after --: --self-test, --music FILE, --no-ui)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
