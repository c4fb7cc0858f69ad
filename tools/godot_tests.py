#!/usr/bin/env python3
"""Runs Cadenza's GDScript test suites, one Godot process per suite file.

    python3 tools/godot_tests.py [--godot PATH] [--project DIR] [--timeout SECONDS] PATHS...

PATHS are suite files, or folders searched recursively for test_*.gd. Prints one line per test,
"PASS suite::test" or "FAIL suite::test — message (file:line)" (further detail indented below),
then "N passed, N failed". Exits 1 if anything failed: a test, a suite that does not load, an
engine error outside tests, a sanitizer's report (shown whole), a crash, a timeout (with which test
ran, whether Godot was still working or waiting, and where each of its threads was), or finding no
tests at all.

Each suite runs in its own Godot, so a crash takes out one suite only. Godot's stdout and stderr
share one pipe, which keeps the runner's protocol lines (see tests/godot_runner/runner.gd) in order
with Godot's own error lines.
"""

import argparse
import collections
import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import stuck_process

REPO = Path(__file__).resolve().parent.parent
RUNNER = REPO / "tests" / "godot_runner" / "runner.gd"
MARK = "@@cadenza-test "
# How Godot prints an error; the lines after it ("   at: ...", a backtrace) are indented.
ENGINE_ERROR = re.compile(r"^(ERROR|SCRIPT ERROR|SHADER ERROR|USER ERROR): ")
AT_LINE = re.compile(r"^\s+at: (.*)")
# Lines of the crash handler that say nothing about the test: C++ frames (addresses) and banners.
CRASH_NOISE = re.compile(r"^\[\d+\] |^=+$|^-- END OF|^Engine version: |^Dumping the backtrace")
TAIL_LINES = 20
# The first line of an AddressSanitizer, ThreadSanitizer or LeakSanitizer report, and its last.
SANITIZER_REPORT = re.compile(r"^(==\d+==)?(WARNING|ERROR): (Address|Thread|Leak)Sanitizer: ")
SANITIZER_SUMMARY = re.compile(r"^SUMMARY: \w+Sanitizer: ")
REPORT_LINES = 80


class Report:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def passed_test(self, name):
        self.passed += 1
        print(f"PASS {name}", flush=True)

    def failed_test(self, name, message, details=()):
        self.failed += 1
        first, *rest = shorten(message).splitlines() or [""]
        print(f"FAIL {name} — {first}", flush=True)
        for line in [*rest, *map(shorten, details)]:
            print(f"    {line}", flush=True)


def shorten(text):
    """Paths under the working folder read better relative to it."""
    return text.replace(str(Path.cwd()) + os.sep, "")


def describe_exit(code):
    if code < 0:
        try:
            return f"Godot crashed ({signal.Signals(-code).name})"
        except ValueError:
            return f"Godot crashed (signal {-code})"
    return f"Godot exited with code {code}"


def split_message(rest):
    """'PATH::TEST "json"' or 'PATH "json"' -> (PATH or PATH::TEST, message)."""
    head, _, encoded = rest.partition(' "')
    try:
        return head, json.loads('"' + encoded)
    except json.JSONDecodeError:
        return head, rest


class SuiteRun:
    """Reads one Godot process's output about one suite and reports what it says."""

    def __init__(self, name, report):
        self.name = name
        self.report = report
        self.phase = "startup"  # then "running" from BEGIN, then "shutdown" from DONE
        self.running = None  # the test that started and has not ended yet
        self.planned = self.finished = self.failures = 0
        self.outside = []  # engine errors outside the runner's span: [phase, text]
        self.last_error = None
        self.tail = collections.deque(maxlen=TAIL_LINES)  # Godot's output since the last START
        self.reports = []  # sanitizer reports: [where, lines]

    def feed(self, line):
        if line.startswith(MARK):
            self.last_error = None
            event, _, rest = line[len(MARK) :].partition(" ")
            self.event(event, rest)
            return
        if SANITIZER_REPORT.match(line):
            self.reports.append([self.running or self.name, [line]])
            return
        if self.reports and not SANITIZER_SUMMARY.match(self.reports[-1][1][-1]):
            self.reports[-1][1].append(line)
            return
        # Between BEGIN and DONE the runner reports every engine error itself.
        if self.phase != "running" and ENGINE_ERROR.match(line):
            self.last_error = [self.phase, line]
            self.outside.append(self.last_error)
        elif self.last_error and AT_LINE.match(line) and "(at:" not in self.last_error[1]:
            self.last_error[1] += f" (at: {AT_LINE.match(line)[1]})"
        else:
            self.last_error = None
        if line.strip() and not CRASH_NOISE.match(line):
            self.tail.append(line)

    def event(self, event, rest):
        head, message = split_message(rest) if event in ("FAIL", "ERROR") else (rest, None)
        test = self.name + "::" + head.rsplit("::", 1)[-1]
        if event == "BEGIN":
            self.phase = "running"
        elif event == "SUITE":
            self.planned = int(rest.split(" ", 1)[0])
        elif event == "START":
            self.running = test
            self.tail.clear()
        elif event == "PASS":
            self.report.passed_test(test)
            self.running, self.finished = None, self.finished + 1
        elif event == "FAIL":
            self.report.failed_test(test, message)
            self.running, self.finished, self.failures = None, self.finished + 1, self.failures + 1
        elif event == "ERROR":
            self.report.failed_test(self.name, message)
            self.failures += 1
        elif event == "DONE":
            self.phase = "shutdown"

    def finish(self, code, timeout=None, stuck=()):
        """Reports what went wrong around the tests, once Godot has exited (or was killed); `stuck`
        says what a Godot that timed out was doing."""
        for where, lines in self.reports:
            first, *rest = lines
            shown = rest[:REPORT_LINES] + (["..."] if len(rest) > REPORT_LINES else [])
            self.report.failed_test(where, first.split(": ", 1)[-1], shown)
        for phase, text in self.outside:
            when = "before the runner started" if phase == "startup" else "after the tests, at shutdown"
            self.report.failed_test(self.name, f"engine error {when}: {text}")
        unfinished = self.planned - self.finished - (1 if self.running else 0)
        not_run = f"; {unfinished} more test(s) did not run" if unfinished > 0 else ""
        where = self.running or self.name
        if timeout is not None:
            self.report.failed_test(
                where, f"timed out after {timeout:g} s; Godot was killed{not_run}", [*self.tail, *stuck])
        elif self.phase != "shutdown":
            if self.running:
                when = "during this test"
            else:
                when = "before the runner started" if self.phase == "startup" else "between tests"
            self.report.failed_test(where, f"{describe_exit(code)} {when}{not_run}", self.tail)
        elif code != (1 if self.failures else 0) and not self.reports:
            self.report.failed_test(self.name, f"{describe_exit(code)} after the tests finished", self.tail)


def output_lines(process):
    """A queue of `process`'s output lines, then None: a thread reads the pipe, so that the wait
    for the next line can time out."""
    lines = queue.Queue()

    def pump():
        for line in process.stdout:
            lines.put(line.rstrip("\n"))
        lines.put(None)

    threading.Thread(target=pump, daemon=True).start()
    return lines


def run_suite(suite, args, report):
    run = SuiteRun(shorten(str(suite)), report)
    command = [args.godot, "--headless", "--path", str(args.project), "-s", str(RUNNER), "--", str(suite)]
    try:
        process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            text=True,
            errors="replace",
            start_new_session=True,  # its own process group, so a timeout kills all of it
        )
    except OSError as error:
        report.failed_test(run.name, f"cannot start Godot ({args.godot}): {error}")
        return

    lines = output_lines(process)
    deadline = time.monotonic() + args.timeout
    while True:
        try:
            line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
        except queue.Empty:
            stuck = stuck_process.describe(process.pid)
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            run.finish(None, timeout=args.timeout, stuck=stuck)
            return
        if line is None:
            break
        run.feed(line)
    run.finish(process.wait())


def find_suites(paths, report):
    suites = []
    for path in paths:
        path = Path(path).resolve()
        if path.is_dir():
            suites += sorted(path.rglob("test_*.gd"))
        elif path.is_file():
            suites.append(path)
        else:
            report.failed_test(shorten(str(path)), "no such file or folder")
    return suites


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--godot", default=os.environ.get("GODOT") or "godot", help="Godot binary ($GODOT or godot)")
    parser.add_argument("--project", type=Path, default=REPO / "godot_project", help="project folder")
    parser.add_argument("--timeout", type=float, default=120, help="seconds per suite (default 120)")
    parser.add_argument("paths", nargs="+", help="suite files or folders of test_*.gd")
    args = parser.parse_args(argv)
    if not (args.project / "project.godot").is_file():
        parser.error(f"no project.godot in {args.project}")
    args.project = args.project.resolve()

    report = Report()
    for suite in find_suites(args.paths, report):
        run_suite(suite, args, report)
    if report.passed == 0 and report.failed == 0:
        report.failed_test(" ".join(args.paths), "no tests found")
    print(f"{report.passed} passed, {report.failed} failed", flush=True)
    return 1 if report.failed else 0


if __name__ == "__main__":
    sys.exit(main())
