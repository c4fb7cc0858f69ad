"""tools/check_binaries.py on tiny libraries built here with the project's cross toolchain (zig):
one that passes per platform, and for each rule one that breaks it, which must fail with a message
naming what is wrong."""

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import check_binaries  # noqa: E402
from fetch_deps import fetch  # noqa: E402

ENTRY = """
#ifdef _WIN32
#define EXPORT __declspec(dllexport)
#else
#define EXPORT __attribute__((visibility("default")))
#endif
EXPORT int cadenza_library_init(void *a, void *b, void *c) { return a != b && b != c; }
"""


def zig():
    return str(fetch("zig") / "ziglang" / "zig")


def build(work, name, target, source, *flags):
    """A shared library `name` built for zig's `target` from C `source` (on Windows with its import
    library STEM.lib beside it, STEM being the name up to its first dot)."""
    stem = name.split(".")[0]
    (work / f"{stem}.c").write_text(source)
    out = work / name
    subprocess.run([zig(), "cc", "-target", target, "-shared", "-O1", "-fvisibility=hidden",
                    str(work / f"{stem}.c"), "-o", str(out), *flags], check=True, capture_output=True, text=True)
    for leftover in work.glob("*.pdb"):
        leftover.unlink()
    return out


def lipo(work, name, *slices):
    """A universal Mach-O from thin ones, by LLVM's lipo (Apple's, on a Mac)."""
    out = work / name
    subprocess.run(["llvm-lipo", "-create", *map(str, slices), "-output", str(out)], check=True)
    return out


def check(tmp_path, *files):
    """(passed, printed lines) of the check on a package folder holding `files`."""
    package = tmp_path / "package"
    package.mkdir(exist_ok=True)
    for file in files:
        file.rename(package / file.name)
    lines, ok = check_binaries.check_tree(package)
    return ok, "\n".join(lines)


@pytest.fixture
def work(tmp_path):
    path = tmp_path / "work"
    path.mkdir()
    return path


def test_a_linux_library_for_glibc_228_exporting_only_the_entry_point_passes(tmp_path, work):
    ok, out = check(tmp_path, build(work, "libcadenza.linux.template_release.x86_64.so", "x86_64-linux-gnu.2.28",
                                    ENTRY + "#include <math.h>\ndouble wave(double x) { return sin(x); }\n", "-lm"))
    assert ok, out
    assert "OK" in out and "NEEDED libm.so.6" in out


def test_a_linux_library_needing_a_newer_glibc_fails(tmp_path, work):
    # arc4random arrived in glibc 2.36: built for 2.36, the library needs GLIBC_2.36.
    library = build(work, "libcadenza.linux.template_debug.x86_64.so", "x86_64-linux-gnu.2.36",
                    ENTRY + "#include <stdlib.h>\nunsigned draw(void) { return arc4random(); }\n")
    ok, out = check(tmp_path, library)
    assert not ok
    assert "needs GLIBC_2.36, newer than 2.28" in out, out


def test_a_linux_library_needing_a_library_glibc_lacks_fails(tmp_path, work):
    helper = build(work, "libhelper.so", "x86_64-linux-gnu.2.28",
                   "__attribute__((visibility(\"default\"))) int helper(void) { return 7; }\n",
                   "-Wl,-soname,libhelper.so.1")
    library = build(work, "libcadenza.linux.template_debug.x86_64.so", "x86_64-linux-gnu.2.28",
                    ENTRY + "int helper(void);\nint use(void) { return helper(); }\n",
                    str(helper))
    helper.unlink()
    ok, out = check(tmp_path, library)
    assert not ok
    assert "needs libhelper.so.1, which is neither a system library it may use nor shipped" in out, out


@pytest.mark.parametrize("name, target", [
    ("libcadenza.linux.template_debug.x86_64.so", "x86_64-linux-gnu.2.28"),
    ("libcadenza.windows.template_debug.x86_64.dll", "x86_64-windows-gnu"),
], ids=["linux", "windows"])
def test_a_library_exporting_more_than_the_entry_point_fails(tmp_path, work, name, target):
    library = build(work, name, target, ENTRY + "EXPORT int leaked_helper(int x) { return x + 1; }\n")
    ok, out = check(tmp_path, library)
    assert not ok
    assert "exports leaked_helper besides cadenza_library_init" in out, out


def test_a_windows_dll_importing_only_system_dlls_passes(tmp_path, work):
    ok, out = check(tmp_path, build(work, "libcadenza.windows.template_release.x86_64.dll", "x86_64-windows-gnu",
                                    ENTRY + "#include <stdio.h>\nint say(void) { return puts(\"hi\"); }\n"))
    assert ok, out
    assert "KERNEL32.dll" in out


def test_a_windows_dll_importing_a_dll_that_is_not_shipped_fails(tmp_path, work):
    helper = build(work, "helper.dll", "x86_64-windows-gnu", "__declspec(dllexport) int helper(void) { return 7; }\n")
    library = build(work, "libcadenza.windows.template_debug.x86_64.dll", "x86_64-windows-gnu",
                    ENTRY + "__declspec(dllimport) int helper(void);\nint use(void) { return helper(); }\n",
                    str(work / "helper.lib"))
    helper.unlink()
    ok, out = check(tmp_path, library)
    assert not ok
    assert "imports helper.dll, which is neither a system DLL it may use nor shipped" in out, out


def macos_universal(work, name, arm64="aarch64-macos.11.0", x86_64="x86_64-macos.10.15", source=ENTRY, flags=()):
    slices = [build(work, f"{arch}.dylib", target, source, *flags) for arch, target in (("arm", arm64), ("x86", x86_64))]
    return lipo(work, name, *slices)


def test_a_macos_universal_library_for_11_0_and_10_15_passes(tmp_path, work):
    ok, out = check(tmp_path, macos_universal(work, "libcadenza.macos.template_release.universal.dylib"))
    assert ok, out
    assert "arm64 macOS >= 11.0, loads /usr/lib/libSystem.B.dylib" in out
    assert "x86_64 macOS >= 10.15" in out


CXX_ENTRY = """
#include <string>
extern "C" __attribute__((visibility("default"))) int cadenza_library_init(void *a, void *b, void *c) {
    // std::to_string is compiled into libc++ itself, whose objects call operator new.
    return static_cast<int>(std::to_string(reinterpret_cast<long long>(a)).size()) + (b != c);
}
"""


def macos_cxx_universal(work, name, *options):
    """A universal C++ library linked as the build links Cadenza's: libc++ statically, hidden visibility."""
    (work / "entry.cpp").write_text(CXX_ENTRY)
    slices = []
    for arch, target in (("arm64", "aarch64-macos.11.0"), ("x86_64", "x86_64-macos.10.15")):
        out = work / f"{arch}-cxx.dylib"
        subprocess.run([zig(), "c++", "-target", target, "-std=c++20", "-shared", "-O1", "-fvisibility=hidden",
                        str(work / "entry.cpp"), *map(str, options), "-o", str(out)],
                       check=True, capture_output=True, text=True)
        slices.append(out)
    return lipo(work, name, *slices)


@pytest.mark.parametrize("options, exported", [
    ((), True),
    (("-fvisibility-global-new-delete=force-hidden",), True),
    (("-fvisibility-global-new-delete=force-hidden", REPO / "gdextension/binding/macos_operator_new.cpp"), False),
], ids=["as-linked", "flag-alone", "own-operator-new"])
def test_a_macos_cxx_library_exports_operator_new_unless_it_has_its_own_hidden_one(tmp_path, work, options, exported):
    # libc++ gives its operator new and delete default visibility, and Zig's Mach-O linker has no
    # export list, so they are exported beside the entry point, the compiler flag alone does not
    # hide libc++'s own; gdextension/binding/macos_operator_new.cpp (built with it) replaces them.
    ok, out = check(tmp_path, macos_cxx_universal(work, "libcadenza.macos.template_debug.universal.dylib", *options))
    assert ok != exported, out
    if exported:
        assert "besides _cadenza_library_init" in out and "__Z" in out, out


def test_a_macos_library_without_the_stated_minimum_fails(tmp_path, work):
    # zig's default minimum is the newest macOS it knows, far past 11.0.
    ok, out = check(tmp_path, macos_universal(work, "libcadenza.macos.template_debug.universal.dylib", arm64="aarch64-macos"))
    assert not ok
    assert "arm64: minimum macOS" in out and "newer than 11.0" in out, out


def test_a_macos_library_with_one_slice_fails(tmp_path, work):
    library = build(work, "libcadenza.macos.template_debug.universal.dylib", "aarch64-macos.11.0", ENTRY)
    ok, out = check(tmp_path, library)
    assert not ok
    assert "has no x86_64 slice" in out, out


def test_a_macos_library_loading_a_library_outside_the_system_fails(tmp_path, work):
    # A text stub of a library installed outside the system's folders, as Apple's SDKs describe theirs.
    helper = work / "libhelper.tbd"
    helper.write_text("--- !tapi-tbd\ntbd-version: 4\ntargets: [ x86_64-macos, arm64-macos ]\n"
                      "install-name: '/usr/local/lib/libhelper.dylib'\nexports:\n"
                      "  - targets: [ x86_64-macos, arm64-macos ]\n    symbols: [ _helper ]\n...\n")
    library = macos_universal(work, "libcadenza.macos.template_debug.universal.dylib",
                              source=ENTRY + "int helper(void);\nint use(void) { return helper(); }\n",
                              flags=[str(helper)])
    ok, out = check(tmp_path, library)
    assert not ok
    assert "loads /usr/local/lib/libhelper.dylib, which is neither a system library it may use nor @loader_path/ shipped" in out, out


def test_an_unexpected_binary_and_a_missing_library_fail(tmp_path, work):
    stray = build(work, "libstray.so", "x86_64-linux-gnu.2.28", "int x(void) { return 1; }\n")
    gdextension = work / "cadenza.gdextension"
    gdextension.write_text('[libraries]\nlinux.debug.x86_64 = "res://addons/cadenza/bin/libcadenza.linux.template_debug.x86_64.so"\n')
    package = tmp_path / "package" / "addons" / "cadenza"
    package.mkdir(parents=True)
    stray.rename(package / stray.name)
    gdextension.rename(package / gdextension.name)
    lines, ok = check_binaries.check_tree(tmp_path / "package")
    out = "\n".join(lines)
    assert not ok
    assert "libstray.so: " in out and "a native binary the package should not contain" in out, out
    assert "names res://addons/cadenza/bin/libcadenza.linux.template_debug.x86_64.so, which is not in the package" in out


def test_a_truncated_binary_is_reported_not_a_crash(tmp_path):
    package = tmp_path / "package"
    package.mkdir()
    (package / "libcadenza.linux.template_debug.x86_64.so").write_bytes(b"\x7fELF\x02\x01" + b"\0" * 20)
    lines, ok = check_binaries.check_tree(package)
    assert not ok
    assert "unreadable binary" in "\n".join(lines)
