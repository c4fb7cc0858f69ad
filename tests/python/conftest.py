"""What the pytest suites share: the cadenza-cli they test, and how Wine runs the Windows programs."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# The one `tools/cadenza test` builds; CADENZA_CLI overrides it.
CLI = Path(os.environ.get("CADENZA_CLI", REPO / "build" / "template_debug" / "cadenza-cli"))


@pytest.fixture(scope="session")
def cli():
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: build it with tools/cadenza build (tools/cadenza test does)")
    return CLI


def wine_environment():
    """Wine with its own prefix in build/ and without its debug chatter. Without the sanitizer
    runtimes `tools/cadenza test --asan` preloads for Godot: Wine is not a sanitized program, and
    under libasan it hangs (measured: unit_tests.exe past 600 s, "failed to deallocate")."""
    env = {key: value for key, value in os.environ.items() if key != "LD_PRELOAD"}
    return dict(env, WINEPREFIX=str(REPO / "build" / "wine"), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
