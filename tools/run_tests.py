#!/usr/bin/env python3
"""Builds Cadenza and runs every test level: C++ unit tests, GDScript tests inside headless Godot,
and pytest, and the checks beside them (the Windows build, the package, the host checks, the soak,
the fuzzers). Prints each level's own report, a line for the checks, then one total line of tests
only, `N passed, N failed`.

Run it through the entry point, which provisions the toolchain:
`tools/cadenza test [--quick | --asan | --tsan]`. --quick leaves out the checks and the tests that
need the package, the Windows build, Wine, a render or an export (pytest's `full` marker, see
tests/python/conftest.py): the verdict on a change to the core or the gestures in minutes.
"""

import argparse
import hashlib
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import stuck_process

REPO = Path(__file__).resolve().parent.parent
GODOT = os.environ.get("GODOT", "godot")
# How much longer everything takes under each sanitizer, measured on this project's 2-core machine
# (ASan about 2-3 times, TSan 5-15 times the plain build): the time limits are scaled by it.
SLOWDOWN = {None: 1, "asan": 3, "tsan": 8}
SUITE_SECONDS = 120  # a GDScript suite's limit in the plain build
UNIT_SECONDS = 300  # the C++ unit tests' limit in the plain build
# What a result counts as: tests (a property of the code, asserted) or checks (a build, a package,
# a soak, a fuzzer's run), reported apart.
TEST, CHECK = "test", "check"


def run(title, command, env=None, timeout=None):
    """Runs `command`, prints its output; past `timeout` s it says what the process was doing and
    where each thread was, then kills it (exit code -9)."""
    print(f"\n=== {title}: {' '.join(command)}", flush=True)
    proc = subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            errors="replace", start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        stuck = stuck_process.describe(proc.pid)
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        out += f"\nFAIL {title}: timed out after {timeout} s and was killed; " + "\n    ".join(stuck) + "\n"
    sys.stdout.write(out)
    sys.stdout.flush()
    return proc.returncode, out


def counts(pattern, output):
    """(passed, failed) from the last match of `pattern` (two groups) in a runner's own summary."""
    found = re.findall(pattern, output, re.M)
    return (int(found[-1][0]), int(found[-1][1])) if found else None


def fuzz(seconds):
    """Builds the libFuzzer targets, replays the inputs that once broke them, then fuzzes each for
    a bounded time from its seed corpus. One result per target."""
    code, _ = run("fuzz build", ["scons", "-Q", f"-j{os.cpu_count() or 2}", "fuzz=yes"])
    if code != 0:
        return ("fuzz", code, (0, 1))
    passed = failed = 0
    for target in sorted((REPO / "build/fuzz").glob("fuzz_*")):
        if not target.is_file() or not os.access(target, os.X_OK):
            continue
        name = target.name.removeprefix("fuzz_")
        regressions = sorted(str(p) for p in (REPO / "tests/fuzz/regressions" / name).glob("*"))
        work = REPO / "build/fuzz/corpus" / name
        artifacts = REPO / "build/fuzz/artifacts" / name
        work.mkdir(parents=True, exist_ok=True)
        artifacts.mkdir(parents=True, exist_ok=True)
        ok = True
        if regressions:
            code, _ = run(f"fuzz {name}: replay", [str(target), *regressions])
            ok = code == 0
        if ok and seconds > 0:
            code, _ = run(f"fuzz {name}: {seconds} s", [
                str(target), f"-max_total_time={seconds}", "-max_len=65536", f"-artifact_prefix={artifacts}/",
                str(work), str(REPO / "tests/fuzz/corpus" / name)])
            ok = code == 0
        print(f"{'PASS' if ok else 'FAIL'} fuzz_{name}")
        passed, failed = passed + ok, failed + (not ok)
    return ("fuzz", 0 if failed == 0 else 1, (passed, failed))


def recorded_result(name, lines):
    """A check's result from the PASS and FAIL lines a host-side tool recorded."""
    passed, failed = sum(line.startswith("PASS") for line in lines), sum(line.startswith("FAIL") for line in lines)
    return (name, 0 if failed == 0 else 1, (passed, failed))


def host_checks():
    """The results tools/host_checks.py wrote on the host before this run (through `tools/cadenza
    test`), counted only if they are of the binaries just built."""
    results = REPO / "build" / "host_checks" / "results.txt"
    print(f"\n=== host checks (outside the toolchain root): {results.relative_to(REPO)}", flush=True)
    if not results.exists():
        print("FAIL host checks: none recorded; run the tests with tools/cadenza test, which runs them on the host")
        return ("host", 1, (0, 1))
    lines = results.read_text().splitlines()
    for line in lines:
        kind, *rest = line.split()
        if kind == "binary" and hashlib.sha256((REPO / "build" / "template_debug" / rest[0]).read_bytes()).hexdigest() != rest[1]:
            print(f"FAIL host checks: recorded for an older build/template_debug/{rest[0]}")
            return ("host", 1, (0, 1))
    print("\n".join(line for line in lines if not line.startswith("binary ")))
    return recorded_result("host", lines)


def standalone_checks():
    """The standalone demo's checks tools/standalone_checks.py wrote on the host before this run
    (through `tools/cadenza test`, for the platforms whose templates are built); None when it ran
    none."""
    results = REPO / "build" / "standalone" / "results.txt"
    if not results.exists():
        return None
    lines = results.read_text().splitlines()
    print("\n=== the standalone demo as players run it (outside the toolchain root):", flush=True)
    print("\n".join(lines))
    result = recorded_result("standalone demo", lines)
    return result if sum(result[2]) > 0 else None


def sanitizer_environment(sanitizer, variant):
    """The environment the tests run in: under a sanitizer, its runtime preloaded into the
    (uninstrumented) Godot and every other program, with its options."""
    env = dict(os.environ)
    if not sanitizer:
        return env
    env["CADENZA_SANITIZER"] = sanitizer  # its library counts no frame costs (test_per_frame_path.gd)
    runtimes = {"asan": ("libasan.so", "libubsan.so"), "tsan": ("libtsan.so",)}[sanitizer]
    runtimes = [subprocess.check_output(["g++", f"-print-file-name={lib}"], text=True).strip() for lib in runtimes]
    # no_deepbind comes first so Godot's dlopen reaches it before the sanitizer's.
    env["LD_PRELOAD"] = " ".join([str(REPO / f"build/{variant}/libno_deepbind.so")] + runtimes)
    if sanitizer == "asan":
        # The engine's own leaks at exit are not ours to report.
        env["ASAN_OPTIONS"] = "detect_leaks=0:halt_on_error=1:abort_on_error=1:verify_asan_link_order=0"
        env["UBSAN_OPTIONS"] = "print_stacktrace=1:halt_on_error=1"
    else:
        # Every report of a run is printed (the runners fail on any), and the process then exits 66;
        # tools/sanitizers/tsan.supp says what is suppressed and why.
        env["TSAN_OPTIONS"] = (f"suppressions={REPO / 'tools/sanitizers/tsan.supp'}:halt_on_error=0:exitcode=66:"
                               "second_deadlock_stack=1:history_size=4")
    return env


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sanitizers = parser.add_mutually_exclusive_group()
    sanitizers.add_argument("--asan", dest="sanitizer", action="store_const", const="asan",
                            help="build and test with AddressSanitizer and UBSan")
    sanitizers.add_argument("--tsan", dest="sanitizer", action="store_const", const="tsan",
                            help="build and test with ThreadSanitizer")
    parser.add_argument("--quick", action="store_true",
                        help="no checks (Windows build, package, host, soak, fuzzing), no tests marked full")
    parser.add_argument("--fuzz-seconds", type=int, default=int(os.environ.get("CADENZA_FUZZ_SECONDS", "20")),
                        help="how long each libFuzzer target runs (default 20 s; 0 only replays known cases)")
    args = parser.parse_args()

    sanitizer = args.sanitizer
    if args.quick and sanitizer:
        parser.error("--quick runs the plain build only")
    results = []
    if sanitizer != "tsan" and not args.quick:  # what pytest checks (TSan runs no pytest)
        # The Windows programs (run under Wine by tests/python/test_portable_programs.py), then the
        # addon package with every platform's libraries, its binaries checked (tools/package.py).
        # What ships is never sanitized: under ASan these are made plain first, and the sanitized
        # build below then puts its library in godot_project for the Godot tests.
        code, _ = run("Windows build", ["scons", f"-j{os.cpu_count() or 2}", "-Q", "platform=windows"])
        results.append(("windows build", code, (1, 0) if code == 0 else (0, 1), CHECK))
        code, _ = run("package", [sys.executable, "tools/package.py"])
        results.append(("package", code, (1, 0) if code == 0 else (0, 1), CHECK))
        results.append((*host_checks(), CHECK))
        if standalone := standalone_checks():
            results.append((*standalone, CHECK))

    build = ["scons", f"-j{os.cpu_count() or 2}", "-Q"] + ([f"{sanitizer}=yes"] if sanitizer else [])
    code, _ = run("build", build)
    if code != 0:
        print("0 passed, 1 failed")
        return 1

    variant = f"template_debug_{sanitizer}" if sanitizer else "template_debug"
    test_env = sanitizer_environment(sanitizer, variant)
    scale = SLOWDOWN[sanitizer]

    code, out = run("C++ unit tests", [f"build/{variant}/unit_tests"], test_env, timeout=UNIT_SECONDS * scale)
    results.append(("unit", code, counts(r"test cases:\s*\d+\s*\|\s*(\d+) passed\s*\|\s*(\d+) failed", out), TEST))
    # The build machine's MIDI renderer (FluidSynth), which is not part of what ships.
    code, out = run("MIDI renderer tests", ["build/tools/render_tests"])
    results.append(("render", code, counts(r"test cases:\s*\d+\s*\|\s*(\d+) passed\s*\|\s*(\d+) failed", out), TEST))

    # The editor loading the extension must print no error or warning at all.
    code, out = run("import", [GODOT, "--headless", "--path", "godot_project", "--import"], test_env)
    complaints = [line for line in out.splitlines() if re.match(r"(SCRIPT )?(ERROR|WARNING):", line)]
    if code != 0 or complaints:
        print("import: the editor printed errors or warnings loading the project" if complaints else "")
        results.append(("import", 1, (0, 1), CHECK))

    code, out = run("GDScript tests", [sys.executable, "tools/godot_tests.py", "--timeout", str(SUITE_SECONDS * scale),
                                       "tests/godot"], test_env)
    results.append(("godot", code, counts(r"^(\d+) passed, (\d+) failed$", out), TEST))

    if not args.quick:
        # A minute of the soak: every kind of source at once, a random change every 1.5 s (each kind
        # of change five times), on the build under test.
        code, _ = run("soak", [sys.executable, "tools/soak.py", "--minutes", "1", "--period", "1.5"], test_env)
        results.append(("soak", code, (1, 0) if code == 0 else (0, 1), CHECK))

    # pytest checks the programs, the package and the training code, most of them not the sanitized
    # build: ASan runs it (it preloads into everything cheaply), TSan does not (Python, torch and
    # Wine under it report their own threads, and it takes half an hour).
    if sanitizer != "tsan":
        selection = ["-m", "not full"] if args.quick else []
        code, out = run("Python tests", [sys.executable, "-m", "pytest", "-q", *selection, "tests/python"], test_env)
        summary = out.strip().splitlines()[-1] if out.strip() else ""
        passed_match, failed_match = re.search(r"(\d+) passed", summary), re.search(r"(\d+) failed", summary)
        pytest_counts = (int(passed_match[1]) if passed_match else 0, int(failed_match[1]) if failed_match else 0)
        results.append(("pytest", code, pytest_counts if passed_match or failed_match else None, TEST))

    # The fuzzers are single-threaded, built with ASan: nothing for TSan to see.
    if sanitizer != "tsan" and not args.quick:
        results.append((*fuzz(args.fuzz_seconds), CHECK))

    if sanitizer:
        # The sanitized library replaced the plain one in godot_project; put the plain one back.
        run("restore the plain build", ["scons", "-Q", f"-j{os.cpu_count() or 2}"])

    totals = {TEST: [0, 0], CHECK: [0, 0]}
    ok = True
    for name, code, result, kind in results:
        if result is None:
            print(f"{name}: no summary found")
            result = (0, 1)
        if code != 0 and result[1] == 0:
            result = (result[0], 1)  # a runner failed without counting a failure (a crash): still one
        totals[kind][0] += result[0]
        totals[kind][1] += result[1]
        ok = ok and code == 0 and result[1] == 0
    checks = ", ".join(name for name, *_, kind in results if kind == CHECK)
    print(f"\nchecks ({checks or 'none'}): {totals[CHECK][0]} passed, {totals[CHECK][1]} failed")
    print(f"{totals[TEST][0]} passed, {totals[TEST][1]} failed")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
