"""The soak's verdict (tools/soak.py) on what it observed, each reason it can fail shown failing.
tools/run_tests.py runs a minute of the soak itself, on the build under test."""

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
import soak  # noqa: E402


def observed(**changes):
    """What a clean soak observes; `changes` spoils one part of it."""
    result = {"exit": 0, "exit_text": "", "unexpected": [], "growth_mb": 0.5, "hours": 1.0,
              "baseline": {"threads": 30, "files": 40}, "end": {"threads": 30, "files": 40},
              "beats_after_restore": {"stream": 9, "bus": 8, "midi": 7}, "changes": {"model": 2},
              "expected": ["ERROR: MusicGestureModifier3D: the model is not used, ..."]}
    result.update(changes)
    return result


def test_the_verdict_passes_a_clean_run_and_fails_each_fault():
    assert soak.verdict(observed()) == []
    assert soak.verdict(observed(exit=-11, exit_text="Godot crashed (SIGSEGV)")) == ["Godot crashed (SIGSEGV)"]
    assert soak.verdict(observed(unexpected=["ERROR: something"])) == ["1 unexpected error line(s)"]
    assert "resident memory grew" in soak.verdict(observed(growth_mb=5.1, hours=1.0))[0]
    assert soak.verdict(observed(growth_mb=4.9, hours=1.0)) == []  # 1 MB/h for an hour, plus the noise
    assert soak.verdict(observed(growth_mb=130.0, hours=0.02, sanitized=True)) == []  # ASan's quarantine
    assert soak.verdict(observed(end={"threads": 31, "files": 40})) == ["threads: 31 at the end, 30 at the baseline"]
    assert soak.verdict(observed(end={"threads": 30, "files": 41})) == ["files: 41 at the end, 40 at the baseline"]
    assert soak.verdict(observed(expected=[])) == ["the corrupt model was given, and no error said so"]
    assert "no beats" in soak.verdict(observed(beats_after_restore={"stream": 9, "bus": 0, "midi": 7}))[0]


def test_growth_is_the_slope_after_the_warm_up():
    # 10 MB of warm-up, then 2 MB an hour with noise on top.
    samples = [(t, 100.0 + (10.0 if t > 60 else t / 6.0) + 2.0 * t / 3600.0 + (0.3 if t % 2 else -0.3), 30, 40)
               for t in range(0, 7200, 5)]
    rate, hours = soak.growth(samples, warmup_end=120.0)
    assert rate == pytest.approx(2.0, abs=0.05)
    assert hours == pytest.approx((7195 - 120) / 3600.0, abs=0.01)
