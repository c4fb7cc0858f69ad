"""Every binary opens the onnxruntime in its own folder (gdextension/core/model/onnxruntime_library.h),
never one the system has: the CLI copied elsewhere without it says so, naming the file it looked
for; with it beside, the model runs from any working folder, started by path or through the PATH, and
loads without onnxruntime's "Schema error" noise."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np

from training.wav import write_wav

REPO = Path(__file__).resolve().parents[2]
MODEL = REPO / "models" / "default.onnx"
LIBRARY = "libonnxruntime.so.1.23.2"


def features(cli, folder):
    sr = 44100
    y = 0.3 * np.sin(2 * np.pi * 220.0 * np.arange(sr) / sr)
    write_wav(folder / "tone.wav", y, sr)
    proc = subprocess.run([str(cli), "features", str(folder / "tone.wav"), "--out", str(folder / "f.npy"), "--quiet"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return folder / "f.npy"


def model(program, frames, out, cwd, env=None):
    return subprocess.run([str(program), "model", str(MODEL), str(frames), "--out", str(out)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_the_cli_uses_the_onnxruntime_beside_it_and_only_that(cli, tmp_path):
    frames = features(cli, tmp_path)
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.copy2(cli, alone / "cadenza-cli")
    missing = model(alone / "cadenza-cli", frames, tmp_path / "none.npy", cwd=Path(cli).parent)
    assert missing.returncode == 1 and f"{alone / LIBRARY}" in missing.stderr, missing.stderr
    assert "cannot open onnxruntime" in missing.stderr and not (tmp_path / "none.npy").exists()

    shutil.copy2(Path(cli).parent / LIBRARY, alone / LIBRARY)
    by_path = model(alone / "cadenza-cli", frames, tmp_path / "a.npy", cwd="/")
    assert by_path.returncode == 0, by_path.stderr
    # The official library registers its operator schemas once: none of the ~630 "Schema error"
    # lines (and as many blank ones) Debian's onnxruntime printed on every model load.
    assert "Schema error" not in by_path.stderr and "\n\n" not in by_path.stderr, by_path.stderr
    on_path = model("cadenza-cli", frames, tmp_path / "b.npy", cwd="/", env={"PATH": str(alone)})
    assert on_path.returncode == 0, on_path.stderr
    joints = np.load(tmp_path / "a.npy")
    assert joints.shape == (len(np.load(frames)), 42) and np.all(np.isfinite(joints))
    np.testing.assert_array_equal(np.load(tmp_path / "b.npy"), joints)
    assert json.loads((tmp_path / "f.schema.json").read_text())["frame_rate"] == 100
