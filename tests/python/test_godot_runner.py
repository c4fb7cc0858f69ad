"""The GDScript test supervisor (tools/godot_tests.py) on the fixtures in tests/godot_fixtures/,
one per way a suite can go wrong, plus one that passes.

They run in an empty project of their own, so that they test the runner whatever state the
extension in godot_project/ is in (tests/godot/ runs there)."""

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SUPERVISOR = REPO / "tools" / "godot_tests.py"
FIXTURES = "tests/godot_fixtures"
GODOT = shutil.which(os.environ.get("GODOT") or "godot")

pytestmark = pytest.mark.skipif(GODOT is None, reason="no Godot ($GODOT or godot on PATH)")


@pytest.fixture(scope="session")
def project(tmp_path_factory):
    folder = tmp_path_factory.mktemp("project")
    (folder / "project.godot").write_text('config_version=5\n\n[application]\nconfig/name="Cadenza runner tests"\n')
    return folder


@pytest.fixture
def supervise(project):
    """Runs the supervisor from the repository root; returns (exit code, output lines)."""

    def run(*args, godot=None):
        command = [sys.executable, str(SUPERVISOR), "--godot", godot or GODOT, "--project", project, *args]
        result = subprocess.run(list(map(str, command)), cwd=REPO, capture_output=True, text=True, timeout=120)
        return result.returncode, result.stdout.splitlines()

    return run


def suite_file(name):
    return f"{FIXTURES}/fixture_{name}.gd"


def test_passing_suite_exits_zero(supervise):
    suite = suite_file("passing")
    code, lines = supervise(suite)
    assert lines == [
        f"PASS {suite}::test_arithmetic",
        f"PASS {suite}::test_coroutine",
        f"PASS {suite}::test_expected_engine_error",
        "3 passed, 0 failed",
    ]
    assert code == 0


def test_failing_assert_names_test_message_file_and_line(supervise):
    suite = suite_file("failing_assert")
    code, lines = supervise(suite)
    assert lines == [
        f"PASS {suite}::test_passes",
        f"FAIL {suite}::test_fails — sum: expected 3, got 2 ({suite}:10)",
        "1 passed, 1 failed",
    ]
    assert code == 1


def test_script_error_reports_godots_error_text(supervise):
    suite = suite_file("script_error")
    code, lines = supervise(suite)
    assert lines[0].startswith(f"FAIL {suite} — script error: ")
    assert f'Identifier "undeclared_name" not declared in the current scope. ({suite}:7)' in lines[0]
    assert lines[-1] == "0 passed, 1 failed"
    assert code == 1


def test_crash_names_the_running_test_and_what_did_not_run(supervise):
    suite = suite_file("crash")
    code, lines = supervise(suite)
    assert lines[0] == f"PASS {suite}::test_before_crash"
    assert lines[1].startswith(f"FAIL {suite}::test_crashes — Godot crashed")
    assert lines[1].endswith("during this test; 1 more test(s) did not run")
    assert any("fixture_crash deliberately crashes Godot" in line for line in lines[2:])
    assert lines[-1] == "1 passed, 1 failed"
    assert code == 1


def test_timeout_kills_godot_and_names_the_running_test(supervise):
    suite = suite_file("hang")
    start = time.monotonic()
    code, lines = supervise("--timeout", "3", suite)
    assert time.monotonic() - start < 60
    assert lines[0] == f"FAIL {suite}::test_hangs — timed out after 3 s; Godot was killed"
    assert any("still working" in line for line in lines[1:]), lines  # a busy loop is told from a wait
    assert lines[-1] == "0 passed, 1 failed"
    assert code == 1


def test_timeout_tells_a_wait_and_shows_where_each_thread_is(supervise):
    suite = suite_file("wait")
    code, lines = supervise("--timeout", "3", suite)
    assert lines[0] == f"FAIL {suite}::test_waits — timed out after 3 s; Godot was killed"
    assert any("every thread waits (a hang, not slowness)" in line for line in lines[1:]), lines
    threads = [line for line in lines if line.startswith("    Thread ")]
    assert len(threads) >= 2, lines  # gdb's backtrace of every thread: Godot's main one and its workers
    assert any(" in pthread_cond_wait " in line for line in lines), lines  # where the main thread waits
    assert lines[-1] == "0 passed, 1 failed"
    assert code == 1


def test_engine_errors_fail_tests_unless_expected(supervise):
    suite = suite_file("engine_error")
    code, lines = supervise(suite)
    assert lines == [
        f"FAIL {suite}::test_unexpected_push_error — unexpected ERROR: unexpected fixture error"
        f" (in push_error, {suite}:6)",
        f'FAIL {suite}::test_unexpected_cpp_error — unexpected ERROR: Node not found: "no_such_child"'
        f' (relative to "/root/fixture_engine_error"). (in get_node, {suite}:10)',
        f"FAIL {suite}::test_script_runtime_error — unexpected SCRIPT ERROR: Invalid call."
        f" Nonexistent function 'anything (via call)' in base 'Nil'. ({suite}:15)",
        f"PASS {suite}::test_expected_error",
        f'FAIL {suite}::test_expected_error_missing — expected an engine error containing "never raised";'
        " none appeared",
        "1 passed, 4 failed",
    ]
    assert code == 1


def test_exit_in_the_middle_of_a_suite_is_a_failure(supervise):
    code, lines = supervise(suite_file("early_exit"))
    assert lines[0] == f"FAIL {suite_file('early_exit')}::test_quits — Godot exited with code 0 during this test"
    assert lines[-1] == "0 passed, 1 failed"
    assert code == 1


def fake_godot(tmp_path, before="", after=""):
    """A Godot wrapper that prints `before` to stderr first and `after` once Godot has exited."""
    script = tmp_path / "godot"
    script.write_text(
        f'#!/bin/sh\nprintf "{before}" >&2\n"{GODOT}" "$@"\ncode=$?\nprintf "{after}" >&2\nexit $code\n'
    )
    script.chmod(0o755)
    return script


def test_engine_error_at_startup_is_a_failure(supervise, tmp_path):
    godot = fake_godot(tmp_path, before=r"ERROR: extension failed\n   at: load (main.cpp:1)\n")
    code, lines = supervise(suite_file("passing"), godot=godot)
    assert (
        f"FAIL {suite_file('passing')} — engine error before the runner started:"
        " ERROR: extension failed (at: load (main.cpp:1))"
    ) in lines
    assert lines[-1] == "3 passed, 1 failed"
    assert code == 1


def test_engine_error_at_shutdown_is_a_failure(supervise, tmp_path):
    godot = fake_godot(tmp_path, after=r"ERROR: 1 resources still in use at exit.\n")
    code, lines = supervise(suite_file("passing"), godot=godot)
    assert (
        f"FAIL {suite_file('passing')} — engine error after the tests, at shutdown:"
        " ERROR: 1 resources still in use at exit."
    ) in lines
    assert lines[-1] == "3 passed, 1 failed"
    assert code == 1


def test_warnings_and_startup_banner_are_not_failures(supervise, tmp_path):
    godot = fake_godot(tmp_path, before=r"WARNING: harmless\n   at: x (y.cpp:1)\n")
    code, lines = supervise(suite_file("passing"), godot=godot)
    assert lines[-1] == "3 passed, 0 failed"
    assert code == 0


def test_folders_are_searched_for_test_files(supervise, tmp_path):
    # Also shows that a suite may live anywhere and extend test_case.gd by absolute path.
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "test_found.gd").write_text(
        f'extends "{REPO}/tests/godot_runner/test_case.gd"\n\n\nfunc test_found():\n\tassert_eq(2 * 2, 4)\n'
    )
    (tmp_path / "sub" / "helper.gd").write_text("extends RefCounted\n")
    code, lines = supervise(tmp_path)
    assert lines == [f"PASS {tmp_path}/sub/test_found.gd::test_found", "1 passed, 0 failed"]
    assert code == 0


def test_no_tests_is_a_failure(supervise, tmp_path):
    code, lines = supervise(tmp_path)
    assert lines == [f"FAIL {tmp_path} — no tests found", "0 passed, 1 failed"]
    assert code == 1
