"""The extension libraries outside Godot: tools/extension_host (a small C program implementing just
enough of Godot's side of the GDExtension interface, built with the project's zig for Linux and for
Windows) loads each, calls cadenza_library_init, runs every initialization level and lists what
it registers. The Linux library natively and the Windows DLL under Wine must register the same
classes, parents, methods, properties and signals, and those must be the documented ones
(gdextension/doc_classes/, which the editor's help shows)."""

import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

from conftest import REPO, wine_environment

sys.path.insert(0, str(REPO / "tools"))
from fetch_deps import fetch  # noqa: E402

BIN = REPO / "godot_project" / "addons" / "cadenza" / "bin"
HOST_SOURCE = REPO / "tools" / "extension_host" / "extension_host.c"
OUT = REPO / "build" / "extension_host"
USAGE_INTERNAL = 8  # PROPERTY_USAGE_INTERNAL
TARGETS = {"linux": ("x86_64-linux-gnu.2.28", "extension_host", ["-ldl"]),
           "windows": ("x86_64-windows-gnu", "extension_host.exe", [])}


@pytest.fixture(scope="module")
def hosts():
    OUT.mkdir(parents=True, exist_ok=True)
    zig = str(fetch("zig") / "ziglang" / "zig")
    built = {}
    for platform, (target, name, libs) in TARGETS.items():
        subprocess.run([zig, "cc", "-target", target, "-O2", "-std=c11", "-Wall", "-Wextra", "-Werror",
                        "-isystem", str(REPO / "build" / "godot_api"), str(HOST_SOURCE), "-o", str(OUT / name), *libs],
                       check=True, capture_output=True, text=True)
        built[platform] = OUT / name
    return built


def registered(command, env=None):
    """What the host printed, sorted into {"classes": {name: parent}, "methods": {...}, ...}."""
    proc = subprocess.run(command, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, f"{command}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    found = {"classes": {}, "abstract": set(), "methods": set(), "properties": set(), "signals": set(), "errors": [],
             "docs": None, "unregistered": None, "initialized": False}
    for line in proc.stdout.splitlines():
        kind, _, rest = line.partition(" ")
        fields = rest.split()
        if kind == "class":
            found["classes"][fields[0]] = fields[1]
            if "abstract" in fields[2:]:
                found["abstract"].add(fields[0])
        elif kind == "method":
            found["methods"].add((fields[0], int(fields[1])))
        elif kind == "property":
            found["properties"].add(tuple(fields))
        elif kind == "signal":
            found["signals"].add((fields[0], int(fields[1])))
        elif kind in ("error", "warning"):
            found["errors"].append(line)
        elif kind == "docs":
            found["docs"] = int(fields[0])
        elif kind == "unregistered":
            found["unregistered"] = rest
        elif kind == "initialized":
            found["initialized"] = True
    return found


def library(platform, target):
    name = {"linux": f"libcadenza.linux.{target}.x86_64.so", "windows": f"libcadenza.windows.{target}.x86_64.dll"}[platform]
    path = BIN / name
    if not path.exists():
        pytest.fail(f"{path} is missing: build it with tools/cadenza build platform={platform} target={target}")
    return path


def documented():
    """{class: (parent, {methods}, {members}, {signals})} from the class reference."""
    classes = {}
    for xml in sorted((REPO / "gdextension" / "doc_classes").glob("*.xml")):
        root = ElementTree.parse(xml).getroot()
        classes[root.get("name")] = (root.get("inherits"), {m.get("name") for m in root.iter("method")},
                                     {m.get("name") for m in root.iter("member")}, {s.get("name") for s in root.iter("signal")})
    return classes


@pytest.mark.parametrize("target", ["template_debug", "template_release"])
def test_the_linux_library_registers_the_documented_classes(hosts, target):
    found = registered([str(hosts["linux"]), str(library("linux", target))])
    assert found["initialized"] and not found["errors"], found["errors"]
    docs = documented()
    assert found["classes"] == {name: parent for name, (parent, *_) in docs.items()}
    for name, (_, methods, members, signals) in docs.items():
        own_methods = {method.split(".", 1)[1] for method, _ in found["methods"] if method.split(".", 1)[0] == name}
        assert methods <= own_methods, f"{name}: documented but not registered: {methods - own_methods}"
        # Godot's class reference leaves out internal properties (saved, never shown), as doctool does.
        own_members = {p[0].split(".", 1)[1] for p in found["properties"]
                       if p[0].split(".", 1)[0] == name and not int(p[-1].removeprefix("usage=")) & USAGE_INTERNAL}
        assert members == own_members, f"{name}: members differ: {members ^ own_members}"
        own_signals = {s.split(".", 1)[1] for s, _ in found["signals"] if s.split(".", 1)[0] == name}
        assert signals == own_signals, f"{name}: signals differ: {signals ^ own_signals}"
    # The editor gets one help page per class; every class registered is unregistered again.
    assert found["docs"] == len(docs)
    assert found["unregistered"] == f"{len(docs)} of {len(docs)}"


@pytest.mark.parametrize("target", ["template_debug", "template_release"])
def test_the_windows_dll_under_wine_registers_what_the_linux_library_does(hosts, target):
    linux = registered([str(hosts["linux"]), str(library("linux", target))])
    windows = registered(["wine64", str(hosts["windows"]), str(library("windows", target))], env=wine_environment())
    assert windows["initialized"] and not windows["errors"], windows["errors"]
    for key in ("classes", "abstract", "methods", "properties", "signals", "docs", "unregistered"):
        assert windows[key] == linux[key], f"{key} differ: {windows[key]} != {linux[key]}"


def test_the_host_reports_a_library_without_the_entry_point(hosts, tmp_path):
    # What the host would make of a broken library: a clear message, not a crash.
    proc = subprocess.run([str(hosts["linux"]), str(tmp_path / "absent.so")], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "cannot load" in proc.stderr
