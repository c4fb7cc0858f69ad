"""What the pytest suites share: the cadenza-cli they test."""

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
