"""The quick part of training/validate_features.py, with loose bounds: the feature engine (through the
features CLI) against librosa and mir_eval on synthetic material made in the test.

What the bounds were set from, with the debug CLI (quick material, 44.1 kHz, 100 frames/s): MFCC matched to librosa's filter bank and DCT on the engine's framing: r = 1.0000 for
every coefficient, max |diff| 7e-5; against librosa's standard MFCC, r = 0.963..0.998 for
coefficients 1..12 and 0.995 for c0; RMS max relative difference 1.3e-7; pitch on the synthetic
melody: 0% gross errors against pyin and against the notes, voicing agreement 0.92; FluidR3 alto sax:
1.9% against pyin, 0.9% against the notes; clicks at 120 BPM: tempo 121.8 (+1.5%, aubio's own bias),
beat F-measure 0.98; the 20 s band with swing and 2% drift: tempo +1.4%, F 0.98.
"""


import numpy as np
import pytest

pytest.importorskip("librosa")
pytest.importorskip("mir_eval")

from training import validate_features as validator  # noqa: E402  needs librosa



@pytest.fixture(scope="module")
def results(cli, tmp_path_factory):
    return validator.run_suite(cli, tmp_path_factory.mktemp("validation"), quick=True, log=lambda *_: None)


def by_name(rows, prefix):
    found = [r for r in rows if r["piece"].startswith(prefix)]
    assert found, f"no piece named {prefix}..."
    return found


def test_mfcc_is_librosa_filter_bank_and_dct_on_the_engine_framing(results):
    for m in results["mfcc"]:
        assert min(m["matched_corr"]) > 0.999, (m["piece"], m["matched_corr"])
        assert max(m["matched_max_abs_diff"]) < 1e-3, (m["piece"], m["matched_max_abs_diff"])


def test_mfcc_correlates_with_librosa_standard_mfcc(results):
    for m in results["mfcc"]:
        assert min(m["standard_corr"][1:13]) > 0.9, (m["piece"], m["standard_corr"])
        assert m["standard_corr"][0] > 0.95, (m["piece"], m["standard_corr"])


def test_rms_matches_librosa(results):
    for m in results["mfcc"]:
        assert m["rms_corr_librosa_same_frames"] > 0.9999, m
        assert m["rms_max_rel_diff_librosa_same_frames"] < 1e-4, m
        assert m["rms_corr_librosa_centred"] > 0.98, m
        assert m["loudness_max_abs_diff_db"] < 1e-3, m


def test_pitch_agrees_with_pyin_on_a_synthetic_melody(results):
    (p,) = by_name(results["pitch"], "melody (synth")
    assert p["both_voiced"] > 500
    assert p["gross_error_rate_vs_pyin"] < 0.05, p
    assert p["engine_gross_error_vs_notes"] < 0.05, p
    assert p["voicing_agreement"] > 0.8, p
    assert p["engine_recall_on_notes"] > 0.8, p


def test_pitch_on_a_sampled_instrument_when_fluidsynth_is_there(results):
    if not results["sampled_instruments"]:
        pytest.skip("FluidSynth or the FluidR3 soundfont is missing")
    for p in by_name(results["pitch"], "melody (FluidR3"):
        assert p["gross_error_rate_vs_pyin"] < 0.12, p
        assert p["engine_gross_error_vs_notes"] < 0.1, p
        assert p["voicing_agreement"] > 0.8, p


def test_tempo_and_beats_of_a_click_track(results):
    (b,) = by_name(results["beats"], "clicks 120 BPM")
    assert b["engine_tempo_median_rel_error"] < 0.03, b  # aubio reads 120 BPM as 121.8
    assert b["engine_flag"]["f_measure"] > 0.9, b
    assert b["engine_implied"]["f_measure"] > 0.9, b
    assert abs(b["flag_median_offset_ms"]) < 30, b


def test_beats_of_a_band_with_swing_and_drift(results):
    for b in by_name(results["beats"], "band"):
        assert b["engine_tempo_median_rel_error"] < 0.04, b
        assert b["engine_flag"]["f_measure"] > 0.85, b
        assert b["engine_tempo_octave_ok_fraction"] > 0.9, b


def test_the_report_renders(results):
    text = "\n".join(validator.report_lines(results))
    assert "## (a) MFCC" in text and "## (b) Pitch" in text and "## (c) Tempo" in text
    assert not any(np.isnan(c) for m in results["mfcc"] for c in m["matched_corr"])
