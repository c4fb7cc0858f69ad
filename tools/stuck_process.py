"""What a process that ran out of time was doing, for the test runners' timeout reports: whether it
was still working (a slow machine, a sanitizer, a busy loop) or waiting (a hang), and where each of
its threads was, from gdb (tools/sid-packages.txt installs it in the toolchain root)."""

import os
import re
import shutil
import subprocess
import time

FRAMES_PER_THREAD = 12
# gdb's frame lines carry the arguments' values, which say nothing about where a thread is.
ARGUMENTS = re.compile(r" \(.*?\) (at|from) ")
# Frames without a name (Godot's and the C library's, stripped) say nothing either.
UNNAMED = re.compile(r" in \?\? ")


def cpu_seconds(pid):
    """User and system CPU time of every thread of `pid` so far."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def activity(pid, seconds=2.0):
    """One line: how much CPU the process used over `seconds`, and what that says."""
    try:
        before = cpu_seconds(pid)
        time.sleep(seconds)
        used = cpu_seconds(pid) - before
    except (OSError, IndexError, ValueError):
        return "the process is gone"
    if used < 0.05 * seconds:
        return f"it used {used:.2f} s of CPU in {seconds:g} s: every thread waits (a hang, not slowness)"
    return f"it used {used:.2f} s of CPU in {seconds:g} s: still working (too slow for the limit, or spinning)"


def thread_backtraces(pid, timeout=90):
    """gdb's backtrace of every thread of `pid`: its named frames, FRAMES_PER_THREAD at most,
    arguments left out."""
    gdb = shutil.which("gdb")
    if not gdb:
        return ["(no gdb here to show where each thread is; tools/sid-packages.txt installs it)"]
    try:
        out = subprocess.run(
            [gdb, "-nx", "-batch", "-p", str(pid), "-ex", "set pagination off", "-ex", "thread apply all bt"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, text=True,
            errors="replace", timeout=timeout).stdout
    except subprocess.TimeoutExpired:
        return [f"(gdb did not attach within {timeout} s)"]
    lines, frames = [], 0
    for line in out.splitlines():
        if line.startswith("Thread "):
            lines.append(line)
            frames = 0
        elif line.startswith("#") and not UNNAMED.search(line):
            frames += 1
            if frames <= FRAMES_PER_THREAD:
                lines.append("  " + ARGUMENTS.sub(r" \1 ", line))
            elif frames == FRAMES_PER_THREAD + 1:
                lines.append("  ...")
    return lines or ["(gdb printed no threads)"] + out.splitlines()[-5:]


def describe(pid):
    """The activity line, then every thread's backtrace."""
    return [activity(pid), *thread_backtraces(pid)]
