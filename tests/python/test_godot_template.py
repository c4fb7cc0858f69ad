"""The parts of tools/godot_template.py that decide what is built and whether it may ship, without
building a template (that takes an hour: `tools/cadenza check-demo` does it on demand): the
compiler wrappers Godot's SCons calls, the cache key, the pinned downloads and the check of a
built template."""

import dataclasses
import hashlib
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import godot_template  # noqa: E402


def fake_zig(tmp_path):
    """A `zig` that prints the arguments it was given, one a line."""
    zig = tmp_path / "zig"
    zig.write_text('#!/bin/sh\nfor arg; do printf "%s\\n" "$arg"; done\n')
    zig.chmod(0o755)
    return zig


@pytest.mark.parametrize("platform, compiler", [("linux", "clang++"), ("windows", "x86_64-w64-mingw32-clang++")])
def test_the_compiler_wrapper_targets_the_platform_and_drops_gcc_only_link_flags(tmp_path, platform, compiler):
    godot_template.write_wrappers(tmp_path / "bin", platform, str(fake_zig(tmp_path)))
    args = ["-O2", "-o", "godot", "main.o", "-l:libatomic.a", "-static-libgcc", "-static-libstdc++", "-latomic",
            "-lpthread", "a b.o"]
    out = subprocess.run([str(tmp_path / "bin" / compiler), *args], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    target = godot_template.PLATFORMS[platform]["zig_target"]
    assert out == ["c++", "-target", target, "-O2", "-o", "godot", "main.o", "-lpthread", "a b.o"]


def test_the_windows_wrappers_are_what_godots_mingw_build_looks_for(tmp_path):
    godot_template.write_wrappers(tmp_path, "windows", "/zig")
    names = {path.name for path in tmp_path.iterdir()}
    for tool in ("clang", "clang++", "ar", "ranlib", "dlltool", "windres"):
        assert f"x86_64-w64-mingw32-{tool}" in names


def test_the_cache_key_changes_with_every_input():
    key = godot_template.build_hash("linux")
    assert key == godot_template.build_hash("linux"), "the same inputs give the same key"
    assert key != godot_template.build_hash("windows")
    source = godot_template.SOURCES["zlib"]
    changed = dataclasses.replace(source, sha256="0" * 64)
    original = godot_template.SOURCES["zlib"]
    try:
        godot_template.SOURCES["zlib"] = changed
        assert godot_template.build_hash("linux") != key, "another zlib is another build"
    finally:
        godot_template.SOURCES["zlib"] = original
    profile = list(godot_template.PROFILE)
    try:
        godot_template.PROFILE.append("module_gltf_enabled=no")
        assert godot_template.build_hash("linux") != key, "another profile is another build"
    finally:
        godot_template.PROFILE[:] = profile


def mirror_with(tmp_path, pool, name, data):
    folder = tmp_path / "mirror" / "pool" / "main" / pool
    folder.mkdir(parents=True)
    (folder / name).write_bytes(data)
    return f"file://{tmp_path / 'mirror'}"


def test_a_download_is_kept_only_with_its_pinned_checksum(tmp_path, monkeypatch):
    data = b"an orig tarball"
    monkeypatch.setenv("CADENZA_MIRROR", mirror_with(tmp_path, "z/zlib", "zlib_1.orig.tar.gz", data))
    into = tmp_path / "sources"
    into.mkdir()
    good = godot_template.Source("z/zlib", "zlib_1.orig.tar.gz", hashlib.sha256(data).hexdigest())
    assert godot_template.download(good, into).read_bytes() == data
    bad = dataclasses.replace(good, file="zlib_1.orig.tar.gz", sha256="1" * 64)
    (into / bad.file).unlink()
    with pytest.raises(godot_template.TemplateError, match="sha256 .* expected 1111"):
        godot_template.download(bad, into)
    assert list(into.iterdir()) == [], "nothing unchecked is left in the cache"


def test_a_missing_file_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("CADENZA_MIRROR", f"file://{tmp_path}")
    source = godot_template.Source("g/godot", "godot_0.orig.tar.xz", "0" * 64)
    with pytest.raises(godot_template.TemplateError, match="could not download .*godot_0.orig.tar.xz"):
        godot_template.download(source, tmp_path)


def test_the_check_refuses_a_linux_binary_that_needs_more_than_glibc(tmp_path):
    # Debian sid's own Godot: sid's glibc and dozens of its libraries.
    reasons = godot_template.check_template(Path("/usr/bin/godot"), "linux")
    assert any(reason.startswith("needs GLIBC_2.") for reason in reasons), reasons
    assert any(reason.startswith("loads ") and "libstdc++.so.6" in reason for reason in reasons), reasons


def test_the_check_passes_a_binary_built_for_glibc_2_28(tmp_path):
    program = REPO / "build" / "template_debug" / "cadenza-cli"
    if not program.exists():
        pytest.skip("needs the build (tools/cadenza build)")
    assert godot_template.check_template(program, "linux") == []


def test_cached_only_builds_nothing_and_says_which_template_is_missing(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(godot_template, "cache_dir", lambda: tmp_path)
    monkeypatch.setattr(godot_template, "templates", lambda *a, **k: pytest.fail("--cached-only built a template"))
    linux = tmp_path / "templates" / godot_template.build_hash("linux") / godot_template.PLATFORMS["linux"]["template"]
    linux.parent.mkdir(parents=True)
    linux.write_bytes(b"built")
    assert godot_template.main(["--platform", "linux", "--cached-only"]) == 0
    assert godot_template.main(["--cached-only"]) == 3
    out = capsys.readouterr().out
    assert f"linux: {linux}" in out and "windows: not built" in out


def test_the_suite_skips_a_platform_whose_template_is_not_built(tmp_path, monkeypatch):
    import standalone_checks

    checked = []
    monkeypatch.delenv("CADENZA_IN_ROOT", raising=False)
    monkeypatch.setattr(standalone_checks, "template_built", lambda platform: platform == "linux")
    monkeypatch.setattr(standalone_checks, "check", lambda platform: checked.append(platform) or [f"PASS {platform} x"])
    record = tmp_path / "results.txt"
    assert standalone_checks.main(["--if-built", "--record", str(record)]) == 0
    assert checked == ["linux"]
    lines = record.read_text().splitlines()
    assert lines[0] == "PASS linux x" and lines[1].startswith("SKIP windows demo: its template is not built")
    monkeypatch.setattr(standalone_checks, "check", lambda platform: [f"FAIL {platform} x"])
    assert standalone_checks.main(["--if-built", "--record", str(record)]) == 1
