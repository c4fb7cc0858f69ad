#!/usr/bin/env python3
"""Exports the demo as a standalone Linux build in build/export/: the game (cadenza-demo.x86_64 and
its .pck), the extension, in cadenza_libs/ every native library the extension loads that Godot
itself does not, and cadenza-demo, the launcher to run. Run it through the entry point, which
provisions the toolchain: `tools/cadenza export`.

    python3 tools/export_demo.py [--out DIR] [--debug]

The libraries reach the export through the [dependencies] section of cadenza.gdextension, which
names godot_project/addons/cadenza/bin/cadenza_libs/; this script fills that folder first. The
launcher puts the folder on LD_LIBRARY_PATH. An rpath in the extension was tried and does not do:
what the dlopened onnxruntime pulls in (libonnx's protobuf and abseil) was still looked up in the
system's folders only.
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
LIBS = BIN / "cadenza_libs"
GODOT = os.environ.get("GODOT", "godot")
NAME = "cadenza-demo.x86_64"
LAUNCHER = "cadenza-demo"
LAUNCHER_SCRIPT = """#!/bin/sh
# Runs the Cadenza demo with the native libraries exported beside it (tools/export_demo.py).
here=$(dirname "$(readlink -f "$0")")
LD_LIBRARY_PATH="$here/cadenza_libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" exec "$here/%s" "$@"
""" % NAME
# The C runtime and the loader: every Linux system has them, and they must match the system's.
SYSTEM = re.compile(r"^(ld-linux.*|linux-vdso.*|libc|libm|libmvec|libdl|libpthread|librt|libresolv)\.so")


def dependencies(path):
    """{soname: file} of every library `path` needs, transitively, as the loader resolves them."""
    out = subprocess.run(["ldd", str(path)], check=True, capture_output=True, text=True).stdout
    found = {}
    for line in out.splitlines():
        match = re.match(r"\s*(\S+) => (/\S+)", line)
        if match:
            found[match[1]] = Path(match[2])
    return found


def onnxruntime():
    """The onnxruntime library the extension opens at run time, by soname (see SConstruct)."""
    libdir = subprocess.check_output(["pkg-config", "--variable=libdir", "libonnxruntime"], text=True).strip()
    library = Path(libdir) / "libonnxruntime.so"
    soname = re.search(r"SONAME\s+(\S+)", subprocess.check_output(["objdump", "-p", str(library)], text=True))[1]
    return soname, library


def template(debug):
    """The export template Godot will use (tools/cadenza links Debian's where Godot looks)."""
    version = re.match(r"\d+\.\d+(\.\d+)?\.[a-z]+",
                       subprocess.check_output([GODOT, "--headless", "--version"], text=True).strip())[0]
    name = "linux_debug.x86_64" if debug else "linux_release.x86_64"
    return Path.home() / ".local/share/godot/export_templates" / version / name


def bundle(extension, godot_template):
    """Copies into LIBS what the extension and onnxruntime need beyond what Godot loads already
    (a library of the same soname that is loaded already is used as it is). Returns the sonames."""
    shutil.rmtree(LIBS, ignore_errors=True)
    soname, library = onnxruntime()
    needed = dependencies(extension) | {soname: library} | dependencies(library)
    ours = {name: path for name, path in needed.items()
            if name not in dependencies(godot_template) and not SYSTEM.match(name)}
    LIBS.mkdir(parents=True)
    for name, path in ours.items():
        shutil.copy2(path.resolve(), LIBS / name)  # under the soname, which is what is looked up
    return sorted(ours)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "build" / "export", help="folder (default build/export)")
    parser.add_argument("--debug", action="store_true", help="the debug variant and template instead of release")
    args = parser.parse_args(argv)
    target = "template_debug" if args.debug else "template_release"
    subprocess.run(["scons", "-C", str(REPO), "-Q", f"-j{os.cpu_count() or 2}", f"target={target}",
                    f"godot_project/addons/cadenza/bin/libcadenza.linux.{target}.x86_64.so",
                    "godot_project/.godot/extension_list.cfg"], check=True)
    godot_template = template(args.debug)
    if not godot_template.exists():
        sys.exit(f"export_demo: no export template at {godot_template} (tools/cadenza provision links Debian's)")
    libraries = bundle(BIN / f"libcadenza.linux.{target}.x86_64.so", godot_template)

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
    launcher = out / LAUNCHER
    launcher.write_text(LAUNCHER_SCRIPT)
    launcher.chmod(0o755)
    size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    print(f"export_demo: {out}, {len(libraries)} libraries in cadenza_libs/, {size / 1e6:.0f} MB in all")
    print(f"run it:  {launcher}   (options after --: --self-test, --music FILE, --no-ui)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
