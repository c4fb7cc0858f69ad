"""The class reference in gdextension/doc_classes/ is complete and in sync with what the extension
registers: Godot's own doctool, merging it with the live ClassDB, must give back the same files,
and every class, method, property and signal must say something."""

import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "gdextension/doc_classes"
GODOT = os.environ.get("GODOT", "godot")


def test_doctool_merge_leaves_the_class_reference_unchanged(tmp_path):
    merged = tmp_path / "doc_classes"
    shutil.copytree(DOCS, merged)
    subprocess.run(
        [GODOT, "--headless", "--doctool", str(tmp_path), "--gdextension-docs"],
        cwd=REPO / "godot_project", check=True, capture_output=True, timeout=120,
    )
    ours = sorted(p.name for p in DOCS.glob("*.xml"))
    assert sorted(p.name for p in merged.glob("*.xml")) == ours, "a registered class has no XML, or an XML no class"
    for name in ours:
        assert (merged / name).read_text() == (DOCS / name).read_text(), (
            f"{name} differs from what the extension registers: run doctool into a copy and diff it"
        )


def test_every_entry_is_described():
    for path in DOCS.glob("*.xml"):
        root = ET.parse(path).getroot()
        assert root.findtext("brief_description").strip(), f"{path.name}: brief_description"
        assert root.findtext("description").strip(), f"{path.name}: description"
        for kind in ("method", "member", "signal"):
            for entry in root.iter(kind):
                text = entry.text if kind == "member" else entry.findtext("description")
                assert text and text.strip(), f"{path.name}: {kind} {entry.get('name')} has no description"


def test_every_class_has_an_icon():
    """Each class the extension registers (one XML each, checked above against the live ClassDB)
    has an [icons] entry in cadenza.gdextension naming an SVG that exists; the GDScript class has
    its @icon."""
    addon = REPO / "godot_project/addons/cadenza"
    text = (addon / "cadenza.gdextension").read_text()
    icons = dict(line.split(" = ", 1) for line in text.split("[icons]", 1)[1].split("[", 1)[0].strip().splitlines())
    for path in DOCS.glob("*.xml"):
        assert path.stem in icons, f"{path.stem} has no icon in cadenza.gdextension"
        icon = addon / icons[path.stem].strip('"').removeprefix("res://addons/cadenza/")
        assert icon.exists() and icon.read_text().startswith("<svg"), icon
    player = (addon / "midi_file_player.gd").read_text()
    assert player.startswith('@icon("res://addons/cadenza/icons/MidiFilePlayer.svg")'), "MidiFilePlayer's @icon"
    assert (addon / "icons/MidiFilePlayer.svg").exists()
