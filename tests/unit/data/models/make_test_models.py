#!/usr/bin/env python3
"""Writes the tiny ONNX models the C++ model runtime's tests load (tests/unit/test_gesture_model.cpp).

    tools/cadenza exec python3 tests/unit/data/models/make_test_models.py [OUT_DIR]

They are made with onnx's helper, not trained: `linear.onnx` follows models/FORMAT.md with known
arithmetic, row by row of the batch (joints = rest pose + features x W + sum(state) / 10, state_out
= state / 2 + [features, 1]) so a test can check every number, and each other file breaks one rule
of the format, or (`loud_nan.onnx`, `loud_huge.onnx`) computes as `linear.onnx` except that a row
whose rms is above 0.05 predicts NaN or 1e30 for every joint: a model that fails for some
characters of a batch only. The files are committed;
tests/python/test_test_models.py checks that this script still makes exactly them.
"""

import re
import sys
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

JOINTS = ("Hips,Spine,Chest,UpperChest,Neck,Head,LeftShoulder,LeftUpperArm,LeftLowerArm,LeftHand,"
          "RightShoulder,RightUpperArm,RightLowerArm,RightHand")
CHANNELS = "rms,beat"
# The feature schema the engine computes now: the models declare it (and one declares the next).
SCHEMA = int(re.search(r"schema_version = (\d+);", (Path(__file__).resolve().parents[4] / "gdextension" / "core" /
                       "features" / "feature_schema.h").read_text()).group(1))
REST_POSE = np.round(np.linspace(-0.5, 0.5, 42), 4)
# W[i][k] = sin(42 i + k) / 10, to 3 decimals: joints move in different directions, so bones turn.
# The rms above which loud_nan.onnx and loud_huge.onnx break down (a click track at full scale
# reaches 0.2; the same at a twentieth stays under 0.02).
LOUD = 0.05
WEIGHTS = np.round(np.sin(np.arange(84, dtype=np.float64)).reshape(2, 42) / 10.0, 3).astype(np.float32)


def model(name="linear", features=("features", ["N", 2]), state=("state", ["N", 3]), joints=("joints", ["N", 42]),
          state_out=("state_out", ["N", 3]), metadata=None, poison=False, feedback=True, outburst=None):
    """feedback=False: state_out = state / 2 alone, which fits any state width. outburst: what every
    joint of a row whose rms (the first channel) is above LOUD becomes."""
    meta = {
        "cadenza.format": "2",
        "cadenza.schema_version": str(SCHEMA),
        "cadenza.channels": CHANNELS,
        "cadenza.frame_rate": "100",
        "cadenza.joints": JOINTS,
        "cadenza.rest_pose": ",".join(f"{v:g}" for v in REST_POSE),
        "cadenza.name": name,
        "cadenza.description": "a test model with known arithmetic, not trained",
        "cadenza.licence": "GPL-3.0-or-later",
    }
    meta.update(metadata or {})
    meta = {k: v for k, v in meta.items() if v is not None}
    width = joints[1][1]
    nodes = [
        helper.make_node("MatMul", [features[0], "weights"], ["moved"]),
        helper.make_node("Add", ["moved", "rest"], ["placed"]),
        helper.make_node("ReduceSum", [state[0], "rows"], ["total"], keepdims=1),
        helper.make_node("Mul", ["total", "tenth"], ["drift"]),
        helper.make_node("Add", ["placed", "drift"], ["posed"]),
        helper.make_node("Div" if poison else "Identity", ["posed", "zero"] if poison else ["posed"],
                         ["sound" if outburst is not None else joints[0]]),
        helper.make_node("Mul", [state[0], "half"], ["halved"]),
        helper.make_node("MatMul", [features[0], "widen"], ["widened"]),
        helper.make_node("Add", ["widened", "one"], ["fed"]),  # [features, 1] in every row
        helper.make_node("Add", ["halved", "fed"], [state_out[0]]) if feedback else
        helper.make_node("Identity", ["halved"], [state_out[0]]),
    ]
    if outburst is not None:
        nodes += [
            helper.make_node("Slice", [features[0], "first", "second", "columns"], ["rms"]),
            helper.make_node("Greater", ["rms", "loud"], ["too_loud"]),
            helper.make_node("Where", ["too_loud", "outburst", "sound"], [joints[0]]),
        ]
    initializers = [
        numpy_helper.from_array(np.ascontiguousarray(WEIGHTS[:, :width]), "weights"),
        numpy_helper.from_array(REST_POSE[:width].astype(np.float32).reshape(1, width), "rest"),
        numpy_helper.from_array(np.zeros((1, width), np.float32), "zero"),
        numpy_helper.from_array(np.array([0.5], np.float32), "half"),
        numpy_helper.from_array(np.array([0.1], np.float32), "tenth"),
        numpy_helper.from_array(np.eye(2, 3, dtype=np.float32), "widen"),
        numpy_helper.from_array(np.array([[0, 0, 1]], np.float32), "one"),
        numpy_helper.from_array(np.array([1], np.int64), "rows"),
    ]
    if outburst is not None:
        initializers += [
            numpy_helper.from_array(np.array([0], np.int64), "first"),
            numpy_helper.from_array(np.array([1], np.int64), "second"),
            numpy_helper.from_array(np.array([1], np.int64), "columns"),
            numpy_helper.from_array(np.array([LOUD], np.float32), "loud"),
            numpy_helper.from_array(np.array([outburst], np.float32), "outburst"),
        ]
    graph = helper.make_graph(
        nodes, name,
        [helper.make_tensor_value_info(n, TensorProto.FLOAT, s) for n, s in (features, state)],
        [helper.make_tensor_value_info(n, TensorProto.FLOAT, s) for n, s in (joints, state_out)],
        initializers)
    m = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)], producer_name="cadenza-tests",
                          ir_version=8)
    helper.set_model_props(m, meta)
    onnx.checker.check_model(m)
    return m


def models():
    return {
        "linear.onnx": model(),
        "poisoned.onnx": model("poisoned", poison=True),
        "loud_nan.onnx": model("loud_nan", outburst=np.nan),
        "loud_huge.onnx": model("loud_huge", outburst=1e30),
        "misnamed.onnx": model("misnamed", features=("x", [1, 2])),
        "unbatched.onnx": model("unbatched", features=("features", [1, 2])),
        "format1.onnx": model("format1", metadata={"cadenza.format": "1"}),
        "huge_state.onnx": model("huge_state", state=("state", ["N", 1 << 40]), state_out=("state_out", ["N", 1 << 40]),
                                  feedback=False),
        "short_joints.onnx": model("short", joints=("joints", ["N", 39])),
        "no_rest_pose.onnx": model("no_rest_pose", metadata={"cadenza.rest_pose": None}),
        "unknown_channel.onnx": model("unknown_channel", metadata={"cadenza.channels": "rms,loudnesss"}),
        "future_schema.onnx": model("future_schema", metadata={"cadenza.schema_version": str(SCHEMA + 1)}),
        "shuffled_joints.onnx": model("shuffled", metadata={"cadenza.joints": JOINTS.replace("Neck,Head", "Head,Neck")}),
        "far_rest_pose.onnx": model("far_rest_pose", metadata={"cadenza.rest_pose": ",".join(["1e30"] + ["0"] * 41)}),
    }


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    out.mkdir(parents=True, exist_ok=True)
    for name, m in models().items():
        partial = out / (name + ".partial")
        partial.write_bytes(m.SerializeToString())
        partial.replace(out / name)
    print(f"wrote {len(models())} models to {out}")


if __name__ == "__main__":
    main()
