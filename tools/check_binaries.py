#!/usr/bin/env python3
"""Checks every native binary of a Cadenza package (the zip, or a folder) loads on a stock system:

- Linux (ELF x86_64): the highest GLIBC_ symbol version needed is at most 2.28 (the official Godot
  Linux builds' floor); NEEDED names only glibc's own libraries (for onnxruntime also the system
  libstdc++ and libgcc_s), plus the shipped onnxruntime.
- Windows (PE x86_64): imports only KERNEL32 and the UCRT (for onnxruntime also the other Windows
  DLLs it uses and the VC++ runtime, which the game must ship: README "Ship your game"), plus the
  shipped onnxruntime.
- macOS (Mach-O): both arm64 and x86_64 slices; load commands name only /usr/lib/libSystem.B.dylib
  (for onnxruntime also the system libraries and frameworks it uses) and @loader_path/ onnxruntime;
  minimum macOS per slice at most the stated one (ours: arm64 11.0, x86_64 10.15; onnxruntime's 13.4).
The lists are SYSTEM_LIBRARIES below.
- Cadenza's own libraries export exactly the entry point, onnxruntime at least OrtGetApiBase.
- Every library the .gdextension names is in the package, and no other native binary is.

Parses the formats itself (struct), so it runs anywhere Python does:

    python3 tools/check_binaries.py build/package/cadenza-0.1.zip [MORE_FILES_OR_FOLDERS...]

Prints one line per binary (OK or FAIL with the reasons) and exits 1 if any failed.
"""

import re
import struct
import sys
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

ENTRY_POINT = "cadenza_library_init"
GLIBC_FLOOR = (2, 28)
LINUX_GLIBC = {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1", "ld-linux-x86-64.so.2"}
# Windows 10's own DLLs: the kernel and the Universal C Runtime (its api-ms-win-crt-* sets).
WINDOWS_BASE = {"kernel32.dll"} | {f"api-ms-win-crt-{name}-l1-1-0.dll" for name in (
    "runtime", "heap", "string", "stdio", "math", "locale", "time", "convert", "environment", "filesystem",
    "utility", "multibyte", "process", "conio", "private")}
# The Microsoft Visual C++ runtime onnxruntime.dll is built against: not part of Windows, so a game
# ships its redistributable (README.md, "Ship your game").
WINDOWS_VC_RUNTIME = {"msvcp140.dll", "msvcp140_1.dll", "vcruntime140.dll", "vcruntime140_1.dll"}
# What each kind of shipped library may load from the system, besides the package's own files.
SYSTEM_LIBRARIES = {
    "linux": {"cadenza": LINUX_GLIBC,
              # onnxruntime's official build links the system C++ runtime (GCC 6's or later).
              "onnxruntime": LINUX_GLIBC | {"libstdc++.so.6", "libgcc_s.so.1"}},
    "windows": {"cadenza": WINDOWS_BASE,
                "onnxruntime": WINDOWS_BASE | WINDOWS_VC_RUNTIME | {
                    "advapi32.dll", "dbghelp.dll", "setupapi.dll", "dxgi.dll", "api-ms-win-core-path-l1-1-0.dll"}},
    "macos": {"cadenza": {"/usr/lib/libSystem.B.dylib"},
              "onnxruntime": {"/usr/lib/libSystem.B.dylib", "/usr/lib/libc++.1.dylib", "/usr/lib/libobjc.A.dylib",
                              "/usr/lib/libiconv.2.dylib"} | {
                  f"/System/Library/Frameworks/{name}.framework/Versions/{version}/{name}"
                  for name, version in (("Foundation", "C"), ("CoreFoundation", "A"), ("CoreML", "A"))}},
}
# Minimum macOS per slice: Cadenza's own, and onnxruntime 1.23.2's official build.
MACOS_MINIMUM = {"cadenza": {"arm64": (11, 0), "x86_64": (10, 15)}, "onnxruntime": {"arm64": (13, 4), "x86_64": (13, 4)}}
# Symbols zig's Mach-O linker puts in every image's export trie: the image header itself.
MACOS_LINKER_SYMBOLS = {"__mh_dylib_header", "___dso_handle"}
MACOS_CPU = {0x0100000C: "arm64", 0x01000007: "x86_64"}


class FormatError(Exception):
    pass


@dataclass
class Binary:
    path: str
    kind: str  # "linux", "windows" or "macos"
    needed: list = field(default_factory=list)
    exports: set = field(default_factory=set)
    glibc: tuple = ()
    glibcxx: tuple = ()
    soname: str = ""
    slices: dict = field(default_factory=dict)  # macOS: arch -> (minimum version, [dylibs], exports)


def version_tuple(text):
    return tuple(int(part) for part in text.split("."))


def version_text(version):
    return ".".join(str(part) for part in version)


def cstring(data, offset):
    end = data.find(b"\0", offset)
    if offset < 0 or offset >= len(data) or end < 0:
        raise FormatError(f"string offset {offset} outside the file")
    return data[offset:end].decode("utf-8", "replace")


def unpack(fmt, data, offset):
    if offset < 0 or offset + struct.calcsize(fmt) > len(data):
        raise FormatError(f"truncated at offset {offset}")
    return struct.unpack_from(fmt, data, offset)


# --- ELF ---------------------------------------------------------------------------------------------

def parse_elf(path, data):
    if data[4] != 2 or data[5] != 1:
        raise FormatError("not a 64-bit little-endian ELF")
    (machine,) = unpack("<H", data, 18)
    if machine != 62:
        raise FormatError(f"ELF machine {machine}, not x86_64")
    shoff, = unpack("<Q", data, 40)
    shentsize, shnum = unpack("<HH", data, 58)
    sections = [unpack("<IIQQQQIIQQ", data, shoff + i * shentsize) for i in range(shnum)]
    binary = Binary(path, "linux")

    def section_bytes(index):
        _, _, _, _, offset, size, *_ = sections[index]
        return data[offset:offset + size]

    versions = []
    for _, kind, _, _, offset, size, link, _, _, entsize in sections:
        if kind == 6:  # SHT_DYNAMIC
            strings = section_bytes(link)
            for i in range(0, size, 16):
                tag, value = unpack("<qQ", data, offset + i)
                if tag == 1:
                    binary.needed.append(cstring(strings, value))
                elif tag == 14:
                    binary.soname = cstring(strings, value)
        elif kind == 11:  # SHT_DYNSYM
            strings = section_bytes(link)
            for i in range(entsize, size, entsize):
                name, info, other, shndx, _, _ = unpack("<IBBHQQ", data, offset + i)
                binding, symbol_type = info >> 4, info & 0xF
                if shndx != 0 and binding in (1, 2) and symbol_type in (1, 2) and other & 3 in (0, 3):
                    binary.exports.add(cstring(strings, name))
        elif kind == 0x6FFFFFFE:  # SHT_GNU_verneed
            strings = section_bytes(link)
            entry = offset
            while True:
                _, count, _, aux, following = unpack("<HHIII", data, entry)
                at = entry + aux
                for _ in range(count):
                    _, _, _, name, next_aux = unpack("<IHHII", data, at)
                    versions.append(cstring(strings, name))
                    at += next_aux
                if following == 0:
                    break
                entry += following
    for prefix in ("GLIBC", "GLIBCXX"):
        found = [version_tuple(v[len(prefix) + 1:]) for v in versions if re.fullmatch(prefix + r"_[0-9.]+", v)]
        setattr(binary, prefix.lower(), max(found, default=()))
    return binary


# --- PE ----------------------------------------------------------------------------------------------

def parse_pe(path, data):
    (pe_offset,) = unpack("<I", data, 0x3C)
    if data[pe_offset:pe_offset + 4] != b"PE\0\0":
        raise FormatError("MZ file without a PE header")
    machine, section_count, _, _, _, optional_size, _ = unpack("<HHIIIHH", data, pe_offset + 4)
    if machine != 0x8664:
        raise FormatError(f"PE machine 0x{machine:x}, not x86_64")
    optional = pe_offset + 24
    (magic,) = unpack("<H", data, optional)
    if magic != 0x20B:
        raise FormatError("not a PE32+ image")
    (directory_count,) = unpack("<I", data, optional + 108)
    directories = [unpack("<II", data, optional + 112 + 8 * i) for i in range(min(directory_count, 16))]
    sections = [unpack("<8sIIII", data, optional + optional_size + 40 * i) for i in range(section_count)]

    def offset_of(rva):
        for _, virtual_size, address, raw_size, raw_offset in sections:
            if address <= rva < address + max(virtual_size, raw_size):
                return raw_offset + rva - address
        raise FormatError(f"RVA 0x{rva:x} is in no section")

    binary = Binary(path, "windows")
    export_rva = directories[0][0] if directories else 0
    if export_rva:
        base = offset_of(export_rva)
        name_count, _, names_rva = unpack("<III", data, base + 24)
        for i in range(name_count):
            (name_rva,) = unpack("<I", data, offset_of(names_rva) + 4 * i)
            binary.exports.add(cstring(data, offset_of(name_rva)))
    if len(directories) > 1 and directories[1][0]:
        at = offset_of(directories[1][0])
        while True:
            lookup, _, _, name_rva, thunks = unpack("<IIIII", data, at)
            if not (lookup or name_rva or thunks):
                break
            binary.needed.append(cstring(data, offset_of(name_rva)))
            at += 20
    if len(directories) > 13 and directories[13][0]:  # delay-loaded DLLs count as imports too
        at = offset_of(directories[13][0])
        while True:
            _, name_rva, *_ = unpack("<8I", data, at)
            if not name_rva:
                break
            binary.needed.append(cstring(data, offset_of(name_rva)))
            at += 32
    return binary


# --- Mach-O ------------------------------------------------------------------------------------------

def uleb128(data, offset):
    value = shift = 0
    while True:
        (byte,) = unpack("B", data, offset)
        offset += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, offset


def trie_exports(data, start, size):
    """The names in a Mach-O export trie: what dyld lets other images bind to."""
    trie = data[start:start + size]
    names, pending, seen = set(), [(0, "")], set()
    while pending:
        node, prefix = pending.pop()
        if node in seen or node >= len(trie):
            raise FormatError("malformed export trie")
        seen.add(node)
        terminal_size, at = uleb128(trie, node)
        if terminal_size:
            names.add(prefix)
        at += terminal_size
        (children,) = unpack("B", trie, at)
        at += 1
        for _ in range(children):
            label = cstring(trie, at)
            at += len(label.encode()) + 1
            child, at = uleb128(trie, at)
            pending.append((child, prefix + label))
    return names


def parse_macho_slice(data):
    magic, cpu, _, _, command_count, _, _ = unpack("<IiiIIII", data, 0)
    if magic != 0xFEEDFACF:
        raise FormatError("not a 64-bit Mach-O slice")
    arch = MACOS_CPU.get(cpu & 0xFFFFFFFF, f"cpu 0x{cpu & 0xFFFFFFFF:x}")
    minimum, dylibs, trie = None, [], None
    at = 32
    for _ in range(command_count):
        command, size = unpack("<II", data, at)
        if command in (0xC, 0x80000018, 0x8000001F, 0x20, 0x80000023):  # LC_*LOAD*_DYLIB, LC_REEXPORT_DYLIB
            (name_offset,) = unpack("<I", data, at + 8)
            dylibs.append(cstring(data, at + name_offset))
        elif command == 0x32:  # LC_BUILD_VERSION
            (version,) = unpack("<I", data, at + 12)
            minimum = (version >> 16, (version >> 8) & 0xFF)
        elif command == 0x24 and minimum is None:  # LC_VERSION_MIN_MACOSX
            (version,) = unpack("<I", data, at + 8)
            minimum = (version >> 16, (version >> 8) & 0xFF)
        elif command in (0x22, 0x80000022):  # LC_DYLD_INFO(_ONLY): the export trie's place
            trie = unpack("<II", data, at + 40)
        elif command == 0x80000033:  # LC_DYLD_EXPORTS_TRIE
            trie = unpack("<II", data, at + 8)
        if size < 8:
            raise FormatError("load command of size < 8")
        at += size
    exports = trie_exports(data, *trie) if trie else set()
    return arch, (minimum, dylibs, exports)


def parse_macho(path, data):
    binary = Binary(path, "macos")
    (magic,) = unpack(">I", data, 0)
    if magic == 0xCAFEBABE:
        (count,) = unpack(">I", data, 4)
        for i in range(count):
            _, _, offset, size, _ = unpack(">iiIII", data, 8 + 20 * i)
            arch, info = parse_macho_slice(data[offset:offset + size])
            binary.slices[arch] = info
    else:
        arch, info = parse_macho_slice(data)
        binary.slices[arch] = info
    return binary


def parse(path):
    """The Binary at `path`, or None if it is not a native binary."""
    data = Path(path).read_bytes()
    if data[:4] == b"\x7fELF":
        return parse_elf(path, data)
    if data[:2] == b"MZ":
        return parse_pe(path, data)
    if data[:4] in (b"\xca\xfe\xba\xbe", b"\xcf\xfa\xed\xfe"):
        return parse_macho(path, data)
    return None


# --- the rules -----------------------------------------------------------------------------------------

def role(path):
    name = Path(path).name.lower()
    if name.startswith("libcadenza."):
        return "cadenza"
    if "onnxruntime" in name:
        return "onnxruntime"
    return "unexpected"


def problems(binary, shipped):
    """Why `binary` would not load on a stock system (empty if it would). `shipped`: the names by
    which the package's own libraries may be referenced."""
    found = []
    kind = role(binary.path)
    if kind == "unexpected":
        return [f"a native binary the package should not contain ({binary.kind})"]

    def check_exports(exports, entry):
        if kind == "cadenza" and exports != {entry}:
            extra = sorted(exports - {entry})
            found.append(f"exports {', '.join(extra[:8])}{' ...' if len(extra) > 8 else ''} besides {entry}"
                         if entry in exports else f"does not export {entry}")
        if kind == "onnxruntime" and not any(name.lstrip("_") == "OrtGetApiBase" for name in exports):
            found.append("does not export OrtGetApiBase")

    if binary.kind == "linux":
        if binary.glibc > GLIBC_FLOOR:
            found.append(f"needs GLIBC_{version_text(binary.glibc)}, newer than {version_text(GLIBC_FLOOR)}")
        allowed = SYSTEM_LIBRARIES["linux"][kind] | shipped
        found += [f"needs {name}, which is neither a system library it may use nor shipped"
                  for name in binary.needed if name not in allowed]
        check_exports(binary.exports, ENTRY_POINT)
    elif binary.kind == "windows":
        allowed = SYSTEM_LIBRARIES["windows"][kind] | {name.lower() for name in shipped}
        found += [f"imports {name}, which is neither a system DLL it may use nor shipped"
                  for name in binary.needed if name.lower() not in allowed]
        check_exports(binary.exports, ENTRY_POINT)
    else:
        for arch in ("arm64", "x86_64"):
            if arch not in binary.slices:
                found.append(f"has no {arch} slice")
        for arch, (minimum, dylibs, exports) in sorted(binary.slices.items()):
            stated = MACOS_MINIMUM[kind].get(arch)
            if stated is None:
                found.append(f"has a slice for {arch}, which Godot's macOS builds do not run")
                continue
            if minimum is None:
                found.append(f"{arch}: states no minimum macOS")
            elif minimum > stated:
                found.append(f"{arch}: minimum macOS {version_text(minimum)}, newer than {version_text(stated)}")
            for dylib in dylibs:
                local = dylib.startswith("@loader_path/") and dylib.removeprefix("@loader_path/") in shipped
                if dylib not in SYSTEM_LIBRARIES["macos"][kind] and not local:
                    found.append(f"{arch}: loads {dylib}, which is neither a system library it may use nor "
                                 "@loader_path/ shipped")
            check_exports(exports - MACOS_LINKER_SYMBOLS, "_" + ENTRY_POINT)
    return found


def summary(binary):
    if binary.kind == "linux":
        runtime = f", GLIBCXX_{version_text(binary.glibcxx)}" if binary.glibcxx else ""
        return f"GLIBC_{version_text(binary.glibc) or 'none'}{runtime}; NEEDED {', '.join(binary.needed) or 'none'}"
    if binary.kind == "windows":
        return f"imports {', '.join(binary.needed) or 'none'}"
    return "; ".join(f"{arch} macOS >= {version_text(minimum) if minimum else '?'}, loads {', '.join(dylibs)}"
                     for arch, (minimum, dylibs, _) in sorted(binary.slices.items()))


def gdextension_paths(text):
    """The res:// paths a .gdextension's [libraries] and [dependencies] name, relative to res://."""
    return sorted(set(re.findall(r'"res://([^"]+)"', text.split("[libraries]", 1)[-1])))


def check_tree(root):
    """(lines, ok) for every file under `root` (a package's unpacked contents)."""
    files = sorted(p for p in Path(root).rglob("*") if p.is_file())
    lines, ok = [], True
    binaries = []
    for path in files:
        try:
            binary = parse(path)
        except (FormatError, struct.error, IndexError) as error:
            lines.append(f"FAIL {path.relative_to(root)}: unreadable binary ({error})")
            ok = False
            continue
        if binary:
            binaries.append(binary)
    shipped = {Path(b.path).name for b in binaries} | {b.soname for b in binaries if b.soname}
    for binary in binaries:
        name = Path(binary.path).relative_to(root)
        reasons = problems(binary, shipped)
        ok = ok and not reasons
        lines.append(f"{'FAIL' if reasons else 'OK  '} {name}: {summary(binary)}" +
                     "".join(f"\n     - {reason}" for reason in reasons))
    for gdextension in (p for p in files if p.suffix == ".gdextension"):
        project = next((parent for parent in gdextension.parents if (parent / "addons").is_dir()), Path(root))
        for relative in gdextension_paths(gdextension.read_text()):
            if not (project / relative).exists():
                lines.append(f"FAIL {gdextension.relative_to(root)}: names res://{relative}, which is not in the package")
                ok = False
    if not binaries:
        lines.append("FAIL no native binaries found")
        ok = False
    return lines, ok


def main(arguments):
    if not arguments:
        print(__doc__.strip().splitlines()[-3].strip(), file=sys.stderr)
        return 2
    ok = True
    with tempfile.TemporaryDirectory() as work:
        for index, argument in enumerate(arguments):
            path = Path(argument)
            if not path.exists():
                print(f"FAIL {argument}: no such file or folder")
                ok = False
                continue
            if zipfile.is_zipfile(path):
                root = Path(work) / str(index)
                with zipfile.ZipFile(path) as archive:
                    archive.extractall(root)
            elif path.is_dir():
                root = path
            else:
                root = Path(work) / str(index)
                root.mkdir()
                (root / path.name).write_bytes(path.read_bytes())
            lines, passed = check_tree(root)
            print(f"{argument}:")
            print("\n".join(lines))
            ok = ok and passed
    print("all binaries pass" if ok else "some binaries fail the check")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
