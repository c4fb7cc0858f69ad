"""`cadenza-cli model` over a features file: it reads the schema beside the features as JSON, in
whatever layout a program rewrote it, and refuses features whose schema does not say, at its top
level, the schema version and frame rate the model steps at."""

import json
import subprocess
from pathlib import Path

import numpy as np

from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]
MODEL = REPO / "models" / "default.onnx"


def features(cli, folder):
    sr = 44100
    write_wav(folder / "tone.wav", 0.3 * np.sin(2 * np.pi * 220.0 * np.arange(sr) / sr), sr)
    proc = subprocess.run([str(cli), "features", str(folder / "tone.wav"), "--out", str(folder / "f.npy"), "--quiet"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return folder / "f.npy"


def model(cli, frames, out):
    return subprocess.run([str(cli), "model", str(MODEL), str(frames), "--out", str(out)], capture_output=True,
                          text=True, timeout=120)


def test_the_schema_is_read_as_json_whatever_its_layout(cli, tmp_path):
    frames = features(cli, tmp_path)
    schema_file = tmp_path / "f.schema.json"
    schema = json.loads(schema_file.read_text())
    # One line without spaces, its keys in the other order.
    schema_file.write_text(json.dumps(dict(reversed(schema.items())), separators=(",", ":")))
    run = model(cli, frames, tmp_path / "j.npy")
    assert run.returncode == 0, run.stderr
    assert np.load(tmp_path / "j.npy").shape == (len(np.load(frames)), 42)


def test_a_schema_that_does_not_say_the_frame_rate_is_refused(cli, tmp_path):
    frames = features(cli, tmp_path)
    schema_file = tmp_path / "f.schema.json"
    schema = json.loads(schema_file.read_text())
    rate = schema.pop("frame_rate")
    # The rate only inside another field, or given as text, is not the schema's.
    for told in ({"source_info": {"frame_rate": rate}}, {"frame_rate": str(rate)}):
        schema_file.write_text(json.dumps(dict(schema, **told)))
        run = model(cli, frames, tmp_path / "j.npy")
        assert run.returncode == 1 and "at -1 frames/s" in run.stderr, run.stderr
    schema_file.write_text("schema_version: 2\nframe_rate: 100\n")  # not JSON
    run = model(cli, frames, tmp_path / "j.npy")
    assert run.returncode == 1 and "says schema -1 at -1 frames/s" in run.stderr, run.stderr
    assert not (tmp_path / "j.npy").exists()
