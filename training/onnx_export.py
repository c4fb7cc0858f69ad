"""A trained checkpoint as one ONNX file of the gesture model format (models/FORMAT.md).

    python3 -m training.onnx_export build/models/cadenza-gru96.pt models/default.onnx [--licence ...]

The graph is written node by node from the weights (onnx.helper), one frame per call:

- `features` [1, F] raw engine values -> the training set's min-max scaling (x * a + b, folded
  from scaler.json; a channel constant in training gets a = b = 0, as the scaler maps it to 0);
- the model's step in scaled units (training/models.py);
- `joints` [1, 42] = the scaled output mapped back to metres with the joint scaler.

`state` [1, S] packs what the step carries, every part stored so that all zeros is the start of a
performance: thesis-lstm: h (64), c (64), previous output minus the rest pose (42), previous
velocity (42), S = 212; cadenza-gru: h (hidden), output minus the rest pose (42), S = hidden + 42.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from .atomic import replacing
from .models import COORDS, CadenzaGRU, ThesisLSTM
from .skeleton import JOINTS
from .train import load_model

OPSET = 17
LICENCE = "GPL-3.0-or-later"


class Graph:
    """Collects nodes and constant initializers; every value gets a fresh name."""

    def __init__(self):
        self.nodes, self.initializers, self.count = [], [], 0

    def _name(self, hint):
        self.count += 1
        return f"{hint}_{self.count}"

    def const(self, array, hint="c"):
        name = self._name(hint)
        self.initializers.append(numpy_helper.from_array(np.asarray(array, dtype=np.float32), name))
        return name

    def op(self, kind, *inputs, out=None, **attributes):
        out = out or self._name(kind.lower())
        self.nodes.append(helper.make_node(kind, list(inputs), [out], **attributes))
        return out

    def linear(self, x, layer_weight, layer_bias):
        """x @ W^T + b for a torch Linear's weight (out, in) and bias."""
        return self.op("Add", self.op("MatMul", x, self.const(layer_weight.T, "w")), self.const(layer_bias, "b"))

    def split(self, x, sizes):
        outs = [self._name("part") for _ in sizes]
        self.nodes.append(helper.make_node("Split", [x, self._const_int(sizes)], outs, axis=1))
        return outs

    def _const_int(self, values):
        name = self._name("sizes")
        self.initializers.append(numpy_helper.from_array(np.asarray(values, dtype=np.int64), name))
        return name


def _numpy(state_dict):
    return {k: v.detach().cpu().numpy().astype(np.float64) for k, v in state_dict.items()}


def _scaling(scaler, names):
    """(a, b) with scaled = raw * a + b, exactly as training/preprocess.MinMaxScaler."""
    index = [scaler["names"].index(n) for n in names]
    low, high = np.asarray(scaler["min"])[index], np.asarray(scaler["max"])[index]
    span = high - low
    a = np.where(span > 0, 2.0 / np.where(span > 0, span, 1.0), 0.0)
    return a, np.where(span > 0, -1.0 - low * a, 0.0)


def _thesis_step(g, w, x, state, rest):
    hidden = w["cell.weight_hh"].shape[1]
    h, c, position, velocity = g.split(state, [hidden, hidden, COORDS, COORDS])
    previous = g.op("Add", position, g.const(rest, "rest"))
    z = g.linear(g.op("Concat", x, previous, velocity, axis=1), w["input.weight"], w["input.bias"])
    gates = g.op("Add", g.linear(z, w["cell.weight_ih"], w["cell.bias_ih"]), g.linear(h, w["cell.weight_hh"], w["cell.bias_hh"]))
    i, f, cell_in, o = g.split(gates, [hidden] * 4)  # torch's gate order
    c_new = g.op("Add", g.op("Mul", g.op("Sigmoid", f), c), g.op("Mul", g.op("Sigmoid", i), g.op("Tanh", cell_in)))
    h_new = g.op("Mul", g.op("Sigmoid", o), g.op("Tanh", c_new))
    y = g.linear(h_new, w["output.weight"], w["output.bias"])
    state_out = g.op("Concat", h_new, c_new, g.op("Sub", y, g.const(rest, "rest")), g.op("Sub", y, previous), axis=1)
    return y, state_out


def _gru_step(g, w, x, state, rest):
    hidden = w["gru.weight_hh_l0"].shape[1]
    h, offset = g.split(state, [hidden, COORDS])
    gi = g.split(g.linear(x, w["gru.weight_ih_l0"], w["gru.bias_ih_l0"]), [hidden] * 3)  # torch's order r, z, n
    gh = g.split(g.linear(h, w["gru.weight_hh_l0"], w["gru.bias_hh_l0"]), [hidden] * 3)
    r = g.op("Sigmoid", g.op("Add", gi[0], gh[0]))
    z = g.op("Sigmoid", g.op("Add", gi[1], gh[1]))
    n = g.op("Tanh", g.op("Add", gi[2], g.op("Mul", r, gh[2])))
    h_new = g.op("Add", n, g.op("Mul", z, g.op("Sub", h, n)))  # (1 - z) n + z h
    target = g.linear(h_new, w["output.weight"], w["output.bias"])
    share = g.const(1.0 / (1.0 + np.exp(-w["smoothing_logit"])), "share")
    offset_new = g.op("Add", offset, g.op("Mul", share, g.op("Sub", target, offset)))
    return g.op("Add", offset_new, g.const(rest, "rest")), g.op("Concat", h_new, offset_new, axis=1)


def state_size(checkpoint):
    return 2 * checkpoint["hidden"] + 2 * COORDS if checkpoint["kind"] == ThesisLSTM.kind else checkpoint["hidden"] + COORDS


def metadata(checkpoint, licence=LICENCE):
    scaler = checkpoint["scaler"]["joints"]
    low, high = np.asarray(scaler["min"]), np.asarray(scaler["max"])
    rest = (np.asarray(checkpoint["rest"], dtype=np.float64) + 1.0) / 2.0 * (high - low) + low
    architecture = ("LSTM(64) fed its previous position and velocity (Bogaers 2020), condition " + checkpoint["condition"]
                    if checkpoint["kind"] == ThesisLSTM.kind else
                    f"GRU({checkpoint['hidden']}) on all {len(checkpoint['channels'])} channels with a learned output low-pass")
    return {
        "cadenza.format": "1",
        "cadenza.schema_version": str(checkpoint["feature_schema"]["schema_version"]),
        "cadenza.channels": ",".join(checkpoint["channels"]),
        "cadenza.frame_rate": str(checkpoint["fps"]),
        "cadenza.joints": ",".join(JOINTS),
        "cadenza.rest_pose": ",".join(f"{v:.6g}" for v in rest),
        "cadenza.name": checkpoint["name"],
        "cadenza.description": f"{architecture}; trained on the musicalgestures pianist video (MediaPipe pose, "
                               f"GPL-3.0 source, {checkpoint['dataset']}); model card: models/README.md",
        "cadenza.licence": licence,
    }


def to_onnx(checkpoint, licence=LICENCE) -> onnx.ModelProto:
    model, checkpoint = load_model(checkpoint)
    if checkpoint["fps"] != 100:
        raise ValueError(f"{checkpoint['name']} was trained at {checkpoint['fps']} frames/s; the format steps at 100")
    w = _numpy(model.state_dict())
    g = Graph()
    a, b = _scaling(checkpoint["scaler"]["features"], checkpoint["channels"])
    x = g.op("Add", g.op("Mul", "features", g.const(a, "feature_scale")), g.const(b, "feature_offset"))
    rest = np.asarray(checkpoint["rest"], dtype=np.float64)
    step = {ThesisLSTM: _thesis_step, CadenzaGRU: _gru_step}[type(model)]
    y, state_out = step(g, w, x, "state", rest)
    joints_scaler = checkpoint["scaler"]["joints"]
    low, high = np.asarray(joints_scaler["min"]), np.asarray(joints_scaler["max"])
    g.op("Add", g.op("Mul", y, g.const((high - low) / 2.0, "joint_scale")), g.const(low + (high - low) / 2.0, "joint_offset"),
         out="joints")
    g.op("Identity", state_out, out="state_out")
    f, s = len(checkpoint["channels"]), state_size(checkpoint)
    graph = helper.make_graph(
        g.nodes, checkpoint["name"],
        [helper.make_tensor_value_info("features", TensorProto.FLOAT, [1, f]),
         helper.make_tensor_value_info("state", TensorProto.FLOAT, [1, s])],
        [helper.make_tensor_value_info("joints", TensorProto.FLOAT, [1, COORDS]),
         helper.make_tensor_value_info("state_out", TensorProto.FLOAT, [1, s])],
        g.initializers)
    proto = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="cadenza training.onnx_export")
    proto.ir_version = 8  # onnxruntime 1.23 reads IR 8 with opset 17
    helper.set_model_props(proto, metadata(checkpoint, licence))
    onnx.checker.check_model(proto, full_check=True)
    return proto


def export(checkpoint, out: Path, licence=LICENCE) -> onnx.ModelProto:
    proto = to_onnx(checkpoint, licence)
    with replacing(out, ".onnx") as temporary:
        onnx.save(proto, temporary)
    return proto


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, help="a .pt file of training.train")
    parser.add_argument("out", type=Path, help="the .onnx file to write")
    parser.add_argument("--licence", default=LICENCE)
    args = parser.parse_args(argv)
    if not args.checkpoint.exists():
        raise SystemExit(f"{args.checkpoint}: no such checkpoint (train it with python3 -m training.train)")
    proto = export(args.checkpoint, args.out, args.licence)
    shapes = {v.name: [d.dim_value for d in v.type.tensor_type.shape.dim] for v in proto.graph.input}
    print(f"{args.out}: {args.out.stat().st_size} bytes, features {shapes['features']}, state {shapes['state']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
