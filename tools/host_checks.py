#!/usr/bin/env python3
"""The checks that must run on the host system itself, outside the toolchain root: the portable
Linux `unit_tests` and `cadenza-cli` on the host's own glibc (Debian 12's 2.36 where CI runs, not
the root's), and `tools/cadenza exec godot --path DIR` for a project outside the repository.

`tools/cadenza test` runs this after building and before tools/run_tests.py, which counts the
results it writes to build/host_checks/results.txt (`PASS name` / `FAIL name: why`, and the
sha256 of each binary tested, so results of an older build are not counted) and compares the
features the host's CLI wrote (build/host_checks/features.npy) with the root's. Standard library
only: the host may have nothing but Python 3.
"""

import hashlib
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BUILD = REPO / "build" / "template_debug"
OUT = REPO / "build" / "host_checks"
RESULTS = OUT / "results.txt"
TEST_AUDIO = REPO / "godot_project" / "demo" / "music" / "traumerei.wav"


def sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def run(command, **kwargs):
    return subprocess.run(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=600, **kwargs)


def unit_tests():
    proc = run([str(BUILD / "unit_tests")])
    summary = re.findall(r"test cases:\s*(\d+)\s*\|\s*(\d+) passed\s*\|\s*(\d+) failed", proc.stdout)
    if proc.returncode != 0 or not summary or summary[-1][2] != "0":
        return f"exit {proc.returncode}: {proc.stdout[-2000:]}"
    return None


def features():
    out = OUT / "features.npy"
    proc = run([str(BUILD / "cadenza-cli"), "features", str(TEST_AUDIO), "--out", str(out), "--quiet"])
    if proc.returncode != 0 or not out.exists():
        return f"exit {proc.returncode}: {proc.stdout[-2000:]}"
    return None


def godot_project_outside_the_repository():
    with tempfile.TemporaryDirectory(prefix="cadenza-host-project-") as project:
        Path(project, "project.godot").write_text('config_version=5\n\n[application]\n\nconfig/name="Host check"\n')
        Path(project, "probe.gd").write_text('extends SceneTree\n\n\nfunc _init():\n'
                                             '\tprint("project at ", ProjectSettings.globalize_path("res://"))\n\tquit()\n')
        proc = run([str(REPO / "tools" / "cadenza"), "exec", "godot", "--headless", "--path", project, "-s", "probe.gd"])
        if f"project at {project}/" not in proc.stdout:
            return f"exit {proc.returncode}: {proc.stdout[-2000:]}"
    return None


def system_folders_stay_the_roots():
    # Named on the command line, /etc must still be the root's own (sid's), not the host's.
    host = Path("/etc/debian_version").read_text().strip()
    proc = run([str(REPO / "tools" / "cadenza"), "exec", "cat", "/etc/debian_version", "/etc"])
    if host in proc.stdout.split() or "sid" not in proc.stdout:
        return f"the root saw the host's /etc/debian_version ({host}): {proc.stdout[-500:]}"
    return None


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    checks = [("host unit_tests", unit_tests), ("host cadenza-cli features", features)]
    if not os.environ.get("CADENZA_IN_ROOT"):
        checks.append(("tools/cadenza exec godot --path a project outside the repository",
                       godot_project_outside_the_repository))
        checks.append(("tools/cadenza exec never mounts a system folder", system_folders_stay_the_roots))
    lines = [f"binary {name} {sha256(BUILD / name)}" for name in ("unit_tests", "cadenza-cli") if (BUILD / name).exists()]
    for name, check in checks:
        try:
            problem = check()
        except (OSError, subprocess.SubprocessError) as error:
            problem = str(error)
        # One line per result: the last lines of what failed are enough to see why.
        lines.append(f"PASS {name}" if problem is None else f"FAIL {name}: {' / '.join(problem.strip().splitlines()[-6:])}")
        print(lines[-1], flush=True)
    partial = RESULTS.with_suffix(".partial")
    partial.write_text("\n".join(lines) + "\n")
    os.replace(partial, RESULTS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
