#!/usr/bin/env python3
"""Builds Godot's own release export templates for the standalone demo, from Debian's `godot`
source package and the Debian sources of the libraries Debian strips from it, with the project's
pinned Zig: a Linux x86_64 template that needs only glibc 2.28's libraries (X11, GL, Vulkan,
PulseAudio and ALSA are opened at run time, as Godot's official templates do) and a Windows x86_64
one that imports only Windows' own DLLs. Run it through the entry point: `tools/cadenza template`.

    python3 tools/godot_template.py [--platform linux|windows|all] [--jobs N]

Every source file is fetched over plain HTTP from the Debian mirror and checked against the sha256
pinned in SOURCES; nothing of Godot's is committed. Sources, the prepared tree (with its object
files, so an interrupted build resumes) and the finished templates are cached under the template
cache (TEMPLATE_CACHE below) by a hash of everything that goes into the build; a template already
there is not built again. Prints the path of each template.
"""

import argparse
import fcntl
import hashlib
import os
import shlex
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
import check_binaries  # noqa: E402
import fetch_deps  # noqa: E402

OVERLAY = REPO / "tools" / "godot_template"
# tools/cadenza mounts $CADENZA_CACHE/godot here inside the toolchain root.
ROOT_CACHE = Path("/var/cache/cadenza-godot")
DEFAULT_MIRROR = "http://deb.debian.org/debian"
GODOT_VERSION = "4.6.3.stable"
# The build keeps both cores busy for about an hour: at the lowest priority it only takes time
# other work leaves (override with CADENZA_NICE).
NICENESS = int(os.environ.get("CADENZA_NICE", "19"))
DOWNLOAD_TIMEOUT_S = 120
DOWNLOAD_TRIES = 3


@dataclass(frozen=True)
class Source:
    pool: str  # the folder under the mirror's pool/main/
    file: str
    sha256: str
    # (path in the tarball's top folder, path under the Godot tree's thirdparty/); a trailing "*"
    # copies the files of that folder without its subfolders.
    layout: tuple = ()


SOURCES = {
    "godot": Source("g/godot", "godot_4.6.3+ds.orig.tar.xz",
                    "2c7f6b7b2566182869d3f50829b8260179137ff169c34026640f9e8f9c3c0506"),
    "zlib": Source("z/zlib", "zlib_1.3.dfsg+really1.3.2.orig.tar.gz",
                   "7b6903eb019983987b7112eccf90f1703f1c6c0e0cede36564bf611d19ca579d", (("*", "zlib"),)),
    "zstd": Source("libz/libzstd", "libzstd_1.5.7+dfsg.orig.tar.xz",
                   "0c092ef267edce57ba7f3f2645c861f72eaf5e76273c6c3632869423464b90a5", (("lib", "zstd"),)),
    "brotli": Source("b/brotli", "brotli_1.2.0.orig.tar.gz",
                     "eb5f7dadf215d0670665fd81566e1fe2dfdc154d983f09142de7299df4c182e6", (("c", "brotli"),)),
    # Godot 4.6.3 bundles libpng 1.6.58; the mirror still serves its orig tarball.
    "libpng": Source("libp/libpng1.6", "libpng1.6_1.6.58.orig.tar.gz",
                     "a9d4df463d36a6e5f9c29bd6f4967312d17e996c1854f3511f833924eb1993cf",
                     (("*", "libpng"), ("intel", "libpng/intel"),
                      ("scripts/pnglibconf.h.prebuilt", "libpng/pnglibconf.h"))),
    "freetype": Source("f/freetype", "freetype_2.14.3+dfsg.orig.tar.xz",
                       "dc1bec263a6fffa436029efe6428f601d6b1a0b800837508ee3e49bbab8f1006",
                       (("include", "freetype/include"), ("src", "freetype/src"))),
    "libogg": Source("libo/libogg", "libogg_1.3.6.orig.tar.xz",
                     "5c8253428e181840cd20d41f3ca16557a9cc04bad4a3d04cce84808677fa1061",
                     (("src/*", "libogg"), ("include/ogg/*", "libogg/ogg"))),
    "libvorbis": Source("libv/libvorbis", "libvorbis_1.3.7.orig.tar.gz",
                        "0e982409a9c3fc82ee06e08205b1355e5c6aa4c36bca58146ef399621b0ce5ab",
                        (("lib", "libvorbis"), ("include/vorbis", "libvorbis/vorbis"))),
    "recastnavigation": Source("r/recastnavigation", "recastnavigation_1.6.0+dfsg.orig.tar.gz",
                               "d2f4a25e6e21d72f0cea4dd45152c790ffb312d7675582126602242102bdfec7",
                               (("Recast", "recastnavigation/Recast"),)),
    # Only the files core's CryptoCore needs are compiled (the mbedtls module is off).
    "mbedtls": Source("m/mbedtls", "mbedtls_3.6.7.orig.tar.bz2",
                      "a7e8bcbec0e6f761b4af24f25677626b35f762f68eef79c08677a363212d11f6",
                      (("include", "mbedtls/include"), ("library", "mbedtls/library"))),
}
# Files Debian's repack removed with the bundled libraries that Godot itself wrote: this project's
# own versions, from tools/godot_template/.
OVERLAY_FILES = {
    "godot_core_mbedtls_config.h": "thirdparty/mbedtls/include/godot_core_mbedtls_config.h",
    "godot_core_mbedtls_platform.c": "thirdparty/mbedtls/library/godot_core_mbedtls_platform.c",
    "libogg_config_types.h": "thirdparty/libogg/ogg/config_types.h",
}
# Fixes to Godot's own code, each (file, text, replacement); the build stops if a text is not
# there. Godot's ALSA MIDI driver calls libasound, which its build opens at run time, but only the
# ALSA audio driver loads it: under any other audio driver (--headless's Dummy, for the
# self-test) opening the MIDI inputs called a null function and crashed.
PATCHES = (
    ("drivers/alsamidi/midi_driver_alsamidi.cpp",
     "Error MIDIDriverALSAMidi::open() {\n\tvoid **hints;\n",
     "Error MIDIDriverALSAMidi::open() {\n\tvoid **hints;\n\n"
     "#ifdef SOWRAP_ENABLED\n"
     "\t// libasound is opened at run time, by the ALSA audio driver only: open it here too.\n"
     "\tconst int quiet = 0;\n"
     "\tif (initialize_asound(quiet)) {\n"
     "\t\treturn ERR_CANT_OPEN;\n"
     "\t}\n"
     "#endif\n"),
)
# Stripped files the build reads but the profile does not use: written empty. The certificate
# bundle feeds only TLS, which the template leaves out (builtin_certs=no keeps it out of the binary).
EMPTY_FILES = ("thirdparty/certs/ca-bundle.crt",)

# The build profile: only what the demo uses. Off: XR, networking and TLS, regular expressions,
# video, FBX import, JPEG and WebP images, ICU text shaping (the fallback text server draws the
# demo's left-to-right labels), SDL gamepads and the screen-reader bridge.
PROFILE = [
    "target=template_release", "arch=x86_64", "debug_symbols=no",
    "module_text_server_adv_enabled=no", "module_text_server_fb_enabled=yes",
    *(f"module_{name}_enabled=no" for name in (
        "openxr", "raycast", "mbedtls", "enet", "upnp", "webrtc", "websocket", "regex", "theora",
        "mobile_vr", "webxr", "fbx", "jpg", "webp")),
    "sdl=no", "accesskit=no", "builtin_certs=no",
]
PLATFORMS = {
    "linux": {
        "zig_target": "x86_64-linux-gnu.2.28",
        "scons": ["platform=linuxbsd", "use_llvm=yes", "lto=none"],
        "built": "bin/godot.linuxbsd.template_release.x86_64.llvm",
        "template": "linux_release.x86_64",
    },
    "windows": {
        "zig_target": "x86_64-windows-gnu",
        # mbedTLS requires its platform layer under MinGW (check_config.h); nothing core compiles of
        # it prints, so its platform.c stays out.
        "scons": ["platform=windows", "use_mingw=yes", "use_llvm=yes", "d3d12=no", "lto=none",
                  "cppdefines=MBEDTLS_PLATFORM_C"],
        "built": "bin/godot.windows.template_release.x86_64.llvm.exe",
        "template": "windows_release_x86_64.exe",
        # The console wrapper Godot exports beside the game, for output in a terminal.
        "extra": {"bin/godot.windows.template_release.x86_64.llvm.console.exe": "windows_release_x86_64_console.exe"},
    },
}


class TemplateError(Exception):
    pass


def log(message):
    print(f"godot_template: {message}", file=sys.stderr, flush=True)


def cache_dir():
    if os.environ.get("CADENZA_GODOT_CACHE"):
        return Path(os.environ["CADENZA_GODOT_CACHE"])
    if ROOT_CACHE.is_dir():
        return ROOT_CACHE
    base = os.environ.get("CADENZA_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "cadenza")
    return Path(base) / "godot"


def mirror():
    return (os.environ.get("CADENZA_MIRROR") or DEFAULT_MIRROR).rstrip("/")


def download(source, into):
    """The source's file in `into`, fetched from the mirror unless a copy with its checksum is there."""
    path = into / source.file
    if path.exists() and fetch_deps.sha256_of(path) == source.sha256:
        return path
    url = f"{mirror()}/pool/main/{source.pool}/{source.file.replace('+', '%2b')}"
    for attempt in range(1, DOWNLOAD_TRIES + 1):
        with tempfile.NamedTemporaryFile(dir=into, delete=False) as partial:
            try:
                with urllib.request.urlopen(url, timeout=DOWNLOAD_TIMEOUT_S) as response:
                    shutil.copyfileobj(response, partial)
            except OSError as error:
                os.unlink(partial.name)
                if attempt == DOWNLOAD_TRIES:
                    raise TemplateError(f"could not download {url}: {error}") from error
                continue
        actual = fetch_deps.sha256_of(partial.name)
        if actual != source.sha256:
            os.unlink(partial.name)
            raise TemplateError(f"{url}: sha256 {actual}, expected {source.sha256}; not used")
        os.replace(partial.name, path)
        return path


def build_hash(platform):
    """What the template depends on: the pinned sources, the overlay files, the profile, the
    platform's options and the compiler."""
    digest = hashlib.sha256()
    for name, source in sorted(SOURCES.items()):
        digest.update(f"{name}:{source.sha256}:{source.layout}\n".encode())
    for name in sorted(OVERLAY_FILES):
        digest.update(name.encode() + (OVERLAY / name).read_bytes())
    digest.update(repr((PROFILE, EMPTY_FILES, PATCHES, PLATFORMS[platform], fetch_deps.PACKAGES["zig"].sha256)).encode())
    digest.update(repr(sorted(wrappers_text(platform, "ZIG", "CACHE").items())).encode())
    return digest.hexdigest()[:16]


def extract_layout(archive, layout, thirdparty):
    """Copies the parts of a library's tarball that Godot's build reads into thirdparty/."""
    with tempfile.TemporaryDirectory(dir=thirdparty) as scratch:
        with tarfile.open(archive) as tar:
            tar.extractall(scratch, filter="data")
        (top,) = [p for p in Path(scratch).iterdir() if p.is_dir()]
        for inside, destination in layout:
            target = thirdparty / destination
            if inside == "*" or inside.endswith("/*"):
                folder = top / inside[:-1] if inside != "*" else top
                target.mkdir(parents=True, exist_ok=True)
                for file in folder.iterdir():
                    if file.is_file():
                        shutil.copy2(file, target / file.name)
            elif (top / inside).is_dir():
                shutil.copytree(top / inside, target, dirs_exist_ok=True)
            else:
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(top / inside, target)


def prepare_tree(tree, archives):
    """Godot's source tree with the stripped libraries put back, once per build hash."""
    if (tree / ".cadenza-prepared").exists():
        return
    shutil.rmtree(tree, ignore_errors=True)
    partial = tree.with_name(tree.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    with tarfile.open(archives["godot"]) as tar:
        tar.extractall(partial, filter="data")
    (top,) = [p for p in partial.iterdir() if p.is_dir()]
    for name, source in SOURCES.items():
        if source.layout:
            extract_layout(archives[name], source.layout, top / "thirdparty")
    for name, destination in OVERLAY_FILES.items():
        shutil.copy2(OVERLAY / name, top / destination)
    for name in EMPTY_FILES:
        (top / name).parent.mkdir(parents=True, exist_ok=True)
        (top / name).touch()
    apply_patches(top)
    (top / ".cadenza-prepared").touch()
    os.rename(top, tree)
    shutil.rmtree(partial, ignore_errors=True)


def apply_patches(top):
    for name, text, replacement in PATCHES:
        path = top / name
        source = path.read_text()
        if source.count(text) != 1:
            raise TemplateError(f"cannot apply the fix to {name}: its text is not there once (another Godot?)")
        path.write_text(source.replace(text, replacement))


def wrappers_text(platform, zig, zig_cache):
    """name -> shell script: the compiler and archiver names Godot's build calls, as Zig. SCons
    runs them without HOME, so they name Zig's cache themselves (the one the extension's build
    fills, so its runtime libraries are built once)."""
    target = PLATFORMS[platform]["zig_target"]
    cache = shlex.quote(zig_cache)
    environment = f"ZIG_GLOBAL_CACHE_DIR={cache} ZIG_LOCAL_CACHE_DIR={cache} "
    # Zig links its own libc++ and compiler-rt (which has the atomics) statically, so the flags that
    # ask GCC for the same are dropped rather than passed on to a linker that has no such library.
    compiler = ('#!/bin/sh\n'
                'for arg; do shift; case "$arg" in -l:libatomic.a | -latomic | -static-libgcc | -static-libstdc++) ;; '
                '*) set -- "$@" "$arg" ;; esac; done\n'
                f'{environment}exec {shlex.quote(zig)} {{tool}} -target {target} "$@"\n')
    tools = {"cc": compiler.format(tool="cc"), "c++": compiler.format(tool="c++"),
             "ar": f'#!/bin/sh\n{environment}exec {shlex.quote(zig)} ar "$@"\n',
             "ranlib": f'#!/bin/sh\n{environment}exec {shlex.quote(zig)} ranlib "$@"\n'}
    if platform == "linux":
        return {"clang": tools["cc"], "clang++": tools["c++"], "ar": tools["ar"], "ranlib": tools["ranlib"]}
    prefix = "x86_64-w64-mingw32-"
    return {prefix + "clang": tools["cc"], prefix + "clang++": tools["c++"], prefix + "ar": tools["ar"],
            prefix + "ranlib": tools["ranlib"], "ar": tools["ar"], "ranlib": tools["ranlib"],
            prefix + "dlltool": f'#!/bin/sh\n{environment}exec {shlex.quote(zig)} dlltool "$@"\n',
            # Godot's Windows build compiles its icon and version resource with windres.
            prefix + "windres": '#!/bin/sh\nexec llvm-windres "$@"\n'}


def zig_cache():
    return os.environ.get("ZIG_GLOBAL_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache", "zig")


def write_wrappers(folder, platform, zig):
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in wrappers_text(platform, zig, zig_cache()).items():
        path = folder / name
        path.write_text(text)
        path.chmod(0o755)


def check_template(path, platform):
    """The template loads on a stock system: the extension's own rules (tools/check_binaries.py)."""
    binary = check_binaries.parse(path)
    allowed = check_binaries.SYSTEM_LIBRARIES[platform]["cadenza"]
    if platform == "windows":
        allowed = allowed | WINDOWS_SYSTEM_DLLS
    reasons = []
    if platform == "linux":
        if binary.glibc and binary.glibc > check_binaries.GLIBC_FLOOR:
            reasons.append(f"needs GLIBC_{check_binaries.version_text(binary.glibc)}")
    extra = sorted(name for name in binary.needed if name.lower() not in allowed)
    if extra:
        reasons.append("loads " + ", ".join(extra))
    return reasons


# Windows' own DLLs Godot's template imports besides the kernel and the UCRT (graphics, input,
# sockets, shell): all ship with every Windows 10 and later.
WINDOWS_SYSTEM_DLLS = {
    "advapi32.dll", "avrt.dll", "bcrypt.dll", "comctl32.dll", "comdlg32.dll", "dinput8.dll",
    "dwmapi.dll", "dwrite.dll", "dxgi.dll", "gdi32.dll", "imm32.dll", "iphlpapi.dll", "ole32.dll",
    "oleaut32.dll", "opengl32.dll", "propsys.dll", "sapi.dll", "setupapi.dll", "shell32.dll",
    "shlwapi.dll", "user32.dll", "uxtheme.dll", "version.dll", "wbemuuid.dll", "winmm.dll",
    "ws2_32.dll", "wsock32.dll", "xinput1_4.dll", "dbghelp.dll", "hid.dll", "ntdll.dll", "ksuser.dll",
    "wintrust.dll", "crypt32.dll", "secur32.dll", "mfplat.dll", "mfreadwrite.dll", "mfuuid.dll",
    "msvcrt.dll", "d3d11.dll", "d3d12.dll", "dxguid.dll", "cfgmgr32.dll", "powrprof.dll",
    "api-ms-win-core-synch-l1-2-0.dll", "api-ms-win-core-path-l1-1-0.dll", "dcomp.dll", "dxcore.dll",
    "dsound.dll", "d3d9.dll", "shcore.dll", "user32.dll"}


def cached_template(root, platform):
    """The platform's finished template for the current inputs, or None."""
    done = root / "templates" / build_hash(platform) / PLATFORMS[platform]["template"]
    return done if done.exists() else None


def build(platform, jobs, archives, root):
    spec = PLATFORMS[platform]
    key = build_hash(platform)
    done = root / "templates" / key / spec["template"]
    if done.exists():
        log(f"{platform}: cached ({done})")
        return done
    tree = root / "trees" / f"{platform}-{key}"
    for stale in (root / "trees").glob(f"{platform}-*"):
        if stale != tree:  # an older profile's tree and objects: about 1 GB each
            shutil.rmtree(stale, ignore_errors=True)
    prepare_tree(tree, archives)
    zig = str(fetch_deps.fetch("zig") / "ziglang" / "zig")
    wrappers = root / "wrappers" / f"{platform}-{key}"
    write_wrappers(wrappers, platform, zig)
    command = ["nice", "-n", str(NICENESS), "scons", f"-j{jobs}", *spec["scons"], *PROFILE]
    if platform == "windows":
        command.append(f"mingw_prefix={wrappers.parent / (wrappers.name + '-prefix')}")
        prefix_bin = wrappers.parent / (wrappers.name + "-prefix") / "bin"
        if prefix_bin.exists() or prefix_bin.is_symlink():
            shutil.rmtree(prefix_bin.parent)
        prefix_bin.parent.mkdir(parents=True)
        prefix_bin.symlink_to(wrappers)
    env = dict(os.environ, PATH=f"{wrappers}:{os.environ.get('PATH', '/usr/bin:/bin')}")
    log(f"{platform}: building in {tree} ({' '.join(command)})")
    started = time.monotonic()
    logfile = root / "logs" / f"{platform}-{key}.log"
    logfile.parent.mkdir(parents=True, exist_ok=True)
    with open(logfile, "a") as out:
        result = subprocess.run(command, cwd=tree, env=env, stdout=out, stderr=subprocess.STDOUT)
    if result.returncode != 0:
        tail = logfile.read_text(errors="replace").splitlines()[-30:]
        raise TemplateError(f"{platform}: scons failed (exit {result.returncode}), log {logfile}:\n" + "\n".join(tail))
    log(f"{platform}: built in {time.monotonic() - started:.0f} s")
    outputs = {spec["built"]: spec["template"], **spec.get("extra", {})}
    for built_name in outputs:
        reasons = check_template(tree / built_name, platform)
        if reasons:
            raise TemplateError(f"{platform}: {built_name} would not run on a stock system: {'; '.join(reasons)}")
    done.parent.mkdir(parents=True, exist_ok=True)
    # The main template last: its presence says the set is complete.
    for built_name, name in sorted(outputs.items(), key=lambda item: item[1] == spec["template"]):
        partial = done.parent / (name + ".partial")
        shutil.copy2(tree / built_name, partial)
        os.replace(partial, done.parent / name)
    return done


def templates(platforms, jobs=2):
    """{platform: path of its release template}, building what the cache lacks."""
    root = cache_dir()
    cached = {platform: cached_template(root, platform) for platform in platforms}
    if all(cached.values()):  # no lock needed: a finished template is never changed
        return cached
    sources = root / "sources"
    sources.mkdir(parents=True, exist_ok=True)
    with open(root / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # one build per cache at a time
        archives = {name: download(source, sources) for name, source in SOURCES.items()}
        return {platform: build(platform, jobs, archives, root) for platform in platforms}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--platform", choices=[*PLATFORMS, "all"], default="all")
    parser.add_argument("--jobs", type=int, default=2, help="parallel compiles (default 2)")
    parser.add_argument("--cached-only", action="store_true",
                        help="build nothing: print the cached templates, exit 3 if one is not built")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    platforms = list(PLATFORMS) if args.platform == "all" else [args.platform]
    if args.cached_only:
        cached = {platform: cached_template(cache_dir(), platform) for platform in platforms}
        for platform, path in cached.items():
            print(f"{platform}: {path or 'not built'}")
        return 0 if all(cached.values()) else 3
    try:
        for platform, path in templates(platforms, args.jobs).items():
            print(f"{platform}: {path}")
    except (TemplateError, fetch_deps.FetchError) as error:
        print(f"godot_template: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
