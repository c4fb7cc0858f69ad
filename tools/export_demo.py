#!/usr/bin/env python3
"""Exports the standalone demo for players' machines: the game, its .pck, the portable extension
and onnxruntime's official library beside it, in a folder and a zip a musician downloads. Run it
through the entry point, which provisions the toolchain: `tools/cadenza export`.

    python3 tools/export_demo.py [--platform linux|windows] [--out DIR] [--sid-template [--debug]]

By default the game is Godot's own release template built from source for ordinary systems
(tools/godot_template.py: glibc 2.28 on Linux, only Windows' DLLs on Windows), built on first use
and cached; the zip is build/export/cadenza-demo-PLATFORM-x86_64.zip. --sid-template uses Debian
sid's Linux template instead, which needs sid's own libraries and so runs only inside the toolchain
root (quick: it is installed already), and allows --debug.

Godot copies onnxruntime through the [dependencies] section of cadenza.gdextension; the extension
opens it from its own folder (gdextension/core/model/onnxruntime_library.h), so the game needs no
launcher and no LD_LIBRARY_PATH.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import godot_template  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
PROJECT = REPO / "godot_project"
BIN = PROJECT / "addons" / "cadenza" / "bin"
GODOT = os.environ.get("GODOT", "godot")
# What the editor that exports needs before it opens the project, on a fresh clone too: the
# extension's library it loads itself (a debug build of Godot loads the debug one) and the music the
# scenes use.
EDITOR_NEEDS = ["godot_project/addons/cadenza/bin/libcadenza.linux.template_debug.x86_64.so",
                "godot_project/.godot/extension_list.cfg", "godot_project/demo/music/traumerei.wav",
                "godot_project/addons/cadenza/examples/music/traumerei_opening.wav"]
# Per platform: the export preset's name (export_presets.cfg), the game's file name, the
# extension's and onnxruntime's, and Godot's names for the templates it looks for.
PLATFORMS = {
    "linux": {"preset": "Linux", "game": "cadenza-demo.x86_64", "extension": "libcadenza.linux.{target}.x86_64.so",
              "onnxruntime": "libonnxruntime.so.1.23.2", "scons": [],
              "templates": {"linux_release.x86_64": "linux_release.x86_64"}},
    "windows": {"preset": "Windows", "game": "cadenza-demo.exe", "extension": "libcadenza.windows.{target}.x86_64.dll",
                "onnxruntime": "onnxruntime.dll", "scons": ["platform=windows"],
                "templates": {"windows_release_x86_64.exe": "windows_release_x86_64.exe",
                              "windows_release_x86_64_console.exe": "windows_release_x86_64_console.exe"}},
}
ZIP_FOLDER = "cadenza-demo"
# onnxruntime's official Windows build links Microsoft's C++ runtime, which is not part of Windows
# and whose DLLs this project has no licence to redistribute: the player installs it once.
WINDOWS_NOTE = """Cadenza demo for Windows

Start cadenza-demo.exe. Plug in a MIDI keyboard or controller (before or after starting): the
panel on the right lists the instruments it finds and marks the one it hears. Without one, the
avatar performs the bundled piece, and the computer keys A to L play notes (Z and X change the
octave). Ctrl+Q quits.

If Windows says MSVCP140.dll or VCRUNTIME140.dll is missing, or the avatar plays without the
learned gestures, install Microsoft's Visual C++ Redistributable (x64), free from Microsoft:
    https://aka.ms/vs/17/release/vc_redist.x64.exe
The learned-gesture runtime (onnxruntime) needs it; many Windows PCs have it already.

Checking it works: cadenza-demo.console.exe --headless -- --self-test
prints one line that ends in PASS or FAIL (why).
"""
LINUX_NOTE = """Cadenza demo for Linux (x86_64, any distribution with glibc 2.28 or later)

Start ./cadenza-demo.x86_64 (from a file manager: mark it executable first). Plug in a MIDI
keyboard or controller (before or after starting): the panel on the right lists the instruments
it finds and marks the one it hears. Without one, the avatar performs the bundled piece, and the
computer keys A to L play notes (Z and X change the octave). Ctrl+Q quits.

It needs a graphics driver with Vulkan or OpenGL 3.3, and PulseAudio, PipeWire or ALSA for sound,
as every Godot game does. Checking it works: ./cadenza-demo.x86_64 --headless -- --self-test
prints one line that ends in PASS or FAIL (why).
"""


class ExportError(Exception):
    pass


def godot_version():
    output = subprocess.check_output([GODOT, "--headless", "--version"], text=True).strip()
    match = re.match(r"\d+\.\d+(\.\d+)?\.[a-z]+", output)
    if not match:
        raise ExportError(f"cannot read Godot's version from {output!r}")
    return match[0]


def sid_template(debug):
    """Debian sid's template, where tools/cadenza links it for Godot (under HOME, whatever
    XDG_DATA_HOME says)."""
    name = "linux_debug.x86_64" if debug else "linux_release.x86_64"
    path = Path.home() / ".local/share/godot/export_templates" / godot_version() / name
    if not path.exists():
        raise ExportError(f"no export template at {path} (tools/cadenza provision links Debian's)")
    return path


def templates_home(platform, scratch, use_sid_template, debug):
    """A data folder for Godot holding only the templates this export is to use (the portable ones
    built first if not cached), so Godot can take no other and the shared data folder is left
    alone."""
    version = godot_version()
    folder = scratch / "godot" / "export_templates" / version
    folder.mkdir(parents=True)
    if use_sid_template:
        template = sid_template(debug)
        (folder / template.name).symlink_to(template.resolve())
        return scratch
    if version != godot_template.GODOT_VERSION:
        raise ExportError(f"the templates are Godot {godot_template.GODOT_VERSION}'s; this Godot is {version}")
    built = godot_template.templates([platform])[platform]
    for name, built_name in PLATFORMS[platform]["templates"].items():
        source = built.parent / built_name
        if not source.exists():
            raise ExportError(f"the {platform} template build has no {built_name} in {built.parent}")
        (folder / name).symlink_to(source)
    return scratch


def export(platform, out, debug=False, use_sid_template=False):
    spec = PLATFORMS[platform]
    target = "template_debug" if debug else "template_release"
    extension = spec["extension"].format(target=target)
    subprocess.run(["scons", "-C", str(REPO), "-Q", "-j2", *EDITOR_NEEDS], check=True)
    subprocess.run(["scons", "-C", str(REPO), "-Q", "-j2", f"target={target}", *spec["scons"],
                    str(BIN.relative_to(REPO) / extension), str(BIN.relative_to(REPO) / spec["onnxruntime"])],
                   check=True)
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="cadenza-export.") as scratch:
        env["XDG_DATA_HOME"] = str(templates_home(platform, Path(scratch), use_sid_template, debug))
        out.mkdir(parents=True, exist_ok=True)
        for old in out.iterdir():
            if old.is_file() or old.is_symlink():
                old.unlink()
        mode = "--export-debug" if debug else "--export-release"
        proc = subprocess.run([GODOT, "--headless", "--path", str(PROJECT), mode, spec["preset"], str(out / spec["game"])],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    problems = [line for line in proc.stdout.splitlines() if re.match(r"(SCRIPT )?(ERROR|WARNING):", line)]
    missing = [name for name in (spec["game"], extension, spec["onnxruntime"]) if not (out / name).exists()]
    if proc.returncode != 0 or problems or missing:
        sys.stdout.write(proc.stdout)
        raise ExportError(f"the {platform} export failed (exit {proc.returncode}"
                          + (f"; missing {', '.join(missing)}" if missing else "") + ")")
    (out / "README.txt").write_text(WINDOWS_NOTE if platform == "windows" else LINUX_NOTE)
    return out


def write_zip(folder, path):
    """The export as one zip with one top folder; executable bits kept for Linux."""
    partial = path.with_name(path.name + ".partial")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
        for file in sorted(folder.iterdir()):
            if file.is_file():
                info = zipfile.ZipInfo.from_file(file, f"{ZIP_FOLDER}/{file.name}")
                info.compress_type = zipfile.ZIP_DEFLATED
                with open(file, "rb") as data:
                    archive.writestr(info, data.read())
    os.replace(partial, path)
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--platform", choices=list(PLATFORMS), default="linux")
    parser.add_argument("--out", type=Path, help="folder (default build/export/PLATFORM)")
    parser.add_argument("--sid-template", action="store_true",
                        help="Debian sid's Linux template (runs only inside the toolchain root)")
    parser.add_argument("--debug", action="store_true", help="the debug variant (with --sid-template)")
    args = parser.parse_args(argv)
    if args.sid_template and args.platform != "linux":
        parser.error("--sid-template is Linux only: Debian has no Windows template")
    if args.debug and not args.sid_template:
        parser.error("the portable templates are release only; --debug needs --sid-template")
    out = (args.out or REPO / "build" / "export" / args.platform).resolve()
    try:
        export(args.platform, out, args.debug, args.sid_template)
    except (ExportError, godot_template.TemplateError) as error:
        print(f"export_demo: {error}", file=sys.stderr)
        return 1
    except subprocess.CalledProcessError as error:
        print(f"export_demo: {' '.join(map(str, error.cmd[:3]))} ... failed (exit {error.returncode})", file=sys.stderr)
        return 1
    size = sum(f.stat().st_size for f in out.iterdir() if f.is_file())
    print(f"export_demo: {out}, {size / 1e6:.0f} MB in all")
    if not args.sid_template:
        archive = write_zip(out, out.parent / f"cadenza-demo-{args.platform}-x86_64.zip")
        print(f"export_demo: {archive}, {archive.stat().st_size / 1e6:.0f} MB")
    print(f"run it:  {out / PLATFORMS[args.platform]['game']}   (options after --: --self-test, --music FILE, --no-ui)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
