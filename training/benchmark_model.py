#!/usr/bin/env python3
"""Times one step of the learned gesture models: the C++ runtime beside PyTorch eager, in one run.

    tools/cadenza build target=template_release
    tools/cadenza exec python3 training/benchmark_model.py [--steps 20000] [--baseline PATH] [--repeats N]

Prints figures; asserts nothing. For each shipped model (models/*.onnx): the C++ runtime
(build/<variant>/benchmark-model: one character, and 100 characters in one batched run), then
the same architecture in PyTorch eager, one step per call under torch.no_grad() at batch 1 and
batch 100, and onnxruntime from Python at batch 1. One thread everywhere. With --baseline, another
build's benchmark-model (say, an older commit's) is timed the same way, the two taking turns
--repeats times. Each figure is wall
time and, in brackets, the timing thread's CPU time: on a shared machine the gap is time spent
waiting for a core.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from training.models import COORDS, CadenzaGRU, ThesisLSTM  # noqa: E402


def cpp(binary: Path, model: Path, steps: int) -> str:
    out = subprocess.run([str(binary), str(model), str(steps)], capture_output=True, text=True, check=True)
    return out.stdout.strip().replace("\n", "; ")


def per_step(fn, steps: int) -> np.ndarray:
    """(wall, CPU) microseconds per call."""
    for _ in range(50):
        fn()
    start, cpu = time.perf_counter(), time.thread_time()
    for _ in range(steps):
        fn()
    return np.array([time.perf_counter() - start, time.thread_time() - cpu]) / steps * 1e6


def text(us: np.ndarray) -> str:
    return f"{us[0]:.2f} us (CPU {us[1]:.2f})"


def torch_eager(kind: str, features: int, batch: int, steps: int) -> np.ndarray:
    import torch

    torch.set_num_threads(1)
    x = torch.rand(batch, features)
    with torch.no_grad():
        if kind == "gru":
            model = CadenzaGRU(features).eval()
            h = torch.zeros(1, batch, model.hidden)
            share = torch.sigmoid(model.smoothing_logit)
            offset = torch.zeros(batch, COORDS)

            def step():
                nonlocal h, offset
                y, h = model.gru(x[:, None], h)
                offset = offset + share * (model.output(y[:, 0]) - offset)
        else:
            model = ThesisLSTM(features).eval()
            state = (torch.zeros(batch, 64), torch.zeros(batch, 64), torch.zeros(batch, COORDS), torch.zeros(batch, COORDS))

            def step():
                nonlocal state
                _, state = model.step(x, state)
        return per_step(step, steps) / batch


def onnxruntime_python(model: Path, steps: int) -> np.ndarray:
    import onnxruntime

    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    session = onnxruntime.InferenceSession(str(model), options, providers=["CPUExecutionProvider"])
    features = np.random.rand(1, session.get_inputs()[0].shape[1]).astype(np.float32)
    state = np.zeros((1, session.get_inputs()[1].shape[1]), np.float32)
    return per_step(lambda: session.run(None, {"features": features, "state": state}), steps)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--baseline", type=Path, help="another build's benchmark-model, timed in turn with this one's")
    parser.add_argument("--repeats", type=int, default=1, help="runs of each C++ runtime, taking turns")
    args = parser.parse_args()
    binary = next((p for p in (REPO / "build" / v / "benchmark-model" for v in ("template_release", "template_debug"))
                   if p.exists()), None)
    if binary is None:
        sys.exit("build/*/benchmark-model is missing: run tools/cadenza build target=template_release")
    runtimes = [("this build", binary)] + ([("baseline", args.baseline.resolve())] if args.baseline else [])
    for label, path in runtimes:
        print(f"C++ runtime, {label}: {path}")
    print(f"{os.cpu_count()} cores, one thread each")
    import onnx

    for model, kind in ((REPO / "models" / "default.onnx", "gru"), (REPO / "models" / "thesis-lstm64-pbr.onnx", "lstm")):
        features = onnx.load(model).graph.input[0].type.tensor_type.shape.dim[1].dim_value  # the file's F
        print(f"\n{model.name} ({features} input channels)")
        for _ in range(args.repeats):
            for label, path in runtimes:
                print(f"  C++ onnxruntime, {label + ':':12s}  {cpp(path, model, args.steps)}")
        for batch in (1, 100):
            print(f"  PyTorch eager, batch {batch:3d}:      "
                  f"{text(torch_eager(kind, features, batch, max(200, args.steps // (10 * batch))))} per character-step")
        print(f"  onnxruntime Python, batch 1:    {text(onnxruntime_python(model, args.steps // 4))} per step")
    return 0


if __name__ == "__main__":
    sys.exit(main())
