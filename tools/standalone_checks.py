#!/usr/bin/env python3
"""Checks the standalone demo as players get it: exports it (`tools/cadenza export`, Godot's own
templates built from source), then runs the exported game's --self-test where a player would:
the Linux build on this machine's own system, outside the toolchain root (Debian 12 here, not
sid), and the Windows build under Wine. Both must print one PASS verdict and exit 0. The templates
themselves are checked when they are built (tools/godot_template.py). Run on the host, through
the entry point: `tools/cadenza check-demo [--platform linux|windows]`.

Standard library only: the host may have nothing but Python 3.
"""

import argparse
import os
import subprocess
import sys
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CADENZA = REPO / "tools" / "cadenza"
VERDICT = "cadenza self-test: "
SELF_TEST_SECONDS = 3
RUN_TIMEOUT_S = 300
# What the zip must hold beside the README, per platform.
SHIPPED = {
    "linux": ["cadenza-demo.x86_64", "cadenza-demo.pck", "libcadenza.linux.template_release.x86_64.so",
              "libonnxruntime.so.1.23.2", "README.txt"],
    "windows": ["cadenza-demo.exe", "cadenza-demo.console.exe", "cadenza-demo.pck",
                "libcadenza.windows.template_release.x86_64.dll", "onnxruntime.dll", "README.txt"],
}


def export(platform):
    proc = subprocess.run([str(CADENZA), "export", "--platform", platform], cwd=REPO, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    if proc.returncode != 0:
        return None, f"the export failed (exit {proc.returncode}):\n{proc.stdout[-3000:]}"
    return REPO / "build" / "export" / platform, None


def zip_problems(platform, folder):
    archive = folder.parent / f"cadenza-demo-{platform}-x86_64.zip"
    if not archive.exists():
        return [f"no {archive.name}"]
    with zipfile.ZipFile(archive) as z:
        names = set(z.namelist())
        modes = {info.filename: info.external_attr >> 16 for info in z.infolist()}
    problems = [f"{archive.name} lacks {name}" for name in SHIPPED[platform] if f"cadenza-demo/{name}" not in names]
    game = f"cadenza-demo/{SHIPPED[platform][0]}"
    if platform == "linux" and game in modes and not modes[game] & 0o111:
        problems.append(f"{game} is not executable in the zip")
    return problems


def verdict(output):
    lines = [line for line in output.splitlines() if line.startswith(VERDICT)]
    return lines[0] if len(lines) == 1 else None


def self_test(platform, folder):
    """(passed, the verdict or why not)."""
    args = ["--headless", "--", f"--self-test={SELF_TEST_SECONDS}"]
    if platform == "linux":
        # Straight on the host: its glibc and nothing from the root.
        env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LD_PRELOAD")}
        command = [str(folder / "cadenza-demo.x86_64"), *args]
    else:
        env = dict(os.environ, CADENZA_PASS_ENV=f"WINEPREFIX={REPO / 'build' / 'wine'} WINEDEBUG=-all "
                                                 "WINEDLLOVERRIDES=mscoree,mshtml=")
        command = [str(CADENZA), "exec", "wine64", str(folder / "cadenza-demo.console.exe"), *args]
    try:
        proc = subprocess.run(command, cwd="/", env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, errors="replace", timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return False, f"no verdict within {RUN_TIMEOUT_S} s"
    line = verdict(proc.stdout)
    if proc.returncode == 0 and line and line.startswith(VERDICT + "PASS"):
        return True, line
    return False, f"exit {proc.returncode}, verdict {line!r}:\n{proc.stdout[-3000:]}"


def check(platform):
    folder, why = export(platform)
    if folder is None:
        return [f"FAIL {platform} export: {why}"]
    results = []
    problems = zip_problems(platform, folder)
    results.append(f"FAIL {platform} zip: {'; '.join(problems)}" if problems else f"PASS {platform} zip")
    passed, line = self_test(platform, folder)
    where = "on this machine's own system" if platform == "linux" else "under Wine"
    results.append(f"{'PASS' if passed else 'FAIL'} {platform} demo self-test {where}: {line}")
    return results


def template_built(platform):
    """Whether the platform's portable template is in the cache (tools/cadenza template builds it)."""
    proc = subprocess.run([str(CADENZA), "template", "--platform", platform, "--cached-only"], cwd=REPO,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return proc.returncode == 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--platform", choices=["linux", "windows", "all"], default="all")
    parser.add_argument("--if-built", action="store_true",
                        help="skip a platform whose template is not built yet, rather than build it (about "
                             "40 minutes a platform cold): what the test suite runs")
    parser.add_argument("--record", type=Path, help="also write the result lines here, for the test suite")
    args = parser.parse_args(argv)
    if os.environ.get("CADENZA_IN_ROOT"):
        print("standalone_checks: run this on the host (tools/cadenza check-demo), not inside the root", file=sys.stderr)
        return 2
    platforms = ["linux", "windows"] if args.platform == "all" else [args.platform]
    results = []
    for platform in platforms:
        if args.if_built and not template_built(platform):
            results.append(f"SKIP {platform} demo: its template is not built (tools/cadenza template)")
            continue
        results += check(platform)
    print("\n".join(results))
    if args.record:
        args.record.parent.mkdir(parents=True, exist_ok=True)
        partial = args.record.with_suffix(".partial")
        partial.write_text("\n".join(results) + "\n")
        os.replace(partial, args.record)
    return 0 if all(line.startswith(("PASS", "SKIP")) for line in results) else 1


if __name__ == "__main__":
    sys.exit(main())
