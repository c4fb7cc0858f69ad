"""A trained checkpoint as one ONNX file of the gesture model format (models/FORMAT.md).

    python3 -m training.onnx_export build/models/cadenza-gru96.pt models/default.onnx [--licence ...]

The graph is written node by node from the weights (onnx.helper), one frame per call for N
characters at once (the symbolic batch dimension N):

- `features` [N, F] raw engine values; the training set's min-max scaling (x * a + b, from
  scaler.json; a channel constant in training gets a = b = 0, as the scaler maps it to 0) is
  folded into the recurrent layer's input weights;
- the model's step in scaled units (training/models.py) as one ONNX GRU or LSTM node;
- `joints` [N, 42] = the scaled output mapped back to metres with the joint scaler, folded into
  the output layer.

`state` [N, S] packs what the step carries, every part stored so that all zeros is the start of a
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
FORMAT = 2  # models/FORMAT.md
BATCH = "N"  # the symbolic batch dimension: one row per character
LICENCE = "GPL-3.0-or-later"


class Graph:
    """Collects nodes and constant initializers; every value gets a fresh name."""

    def __init__(self):
        self.nodes, self.initializers, self.count = [], [], 0

    def _name(self, hint):
        self.count += 1
        return f"{hint}_{self.count}"

    def const(self, array, hint="c", dtype=np.float32):
        name = self._name(hint)
        self.initializers.append(numpy_helper.from_array(np.asarray(array, dtype=dtype), name))
        return name

    def op(self, kind, *inputs, out=None, outs=1, **attributes):
        """One node; its output's name, or a list of `outs` names (an empty input name skips it)."""
        names = [out] if out else [self._name(kind.lower()) for _ in range(outs)]
        self.nodes.append(helper.make_node(kind, list(inputs), names, **attributes))
        return names[0] if outs == 1 else names

    def split(self, x, sizes):
        return self.op("Split", x, self.const(sizes, "sizes", np.int64), outs=len(sizes), axis=1)

    def unsqueeze(self, x):
        """[N, k] -> [1, N, k]: the sequence axis of ONNX's GRU and LSTM, one step long."""
        return self.op("Unsqueeze", x, self.const([0], "axes", np.int64))

    def squeeze(self, x):
        return self.op("Squeeze", x, self.const([0], "axes", np.int64))

    def gemm(self, x, matrix, bias, out=None):
        """x @ matrix + bias in one node."""
        return self.op("Gemm", x, self.const(matrix, "w"), self.const(bias, "b"), out=out)


def _numpy(state_dict):
    return {k: v.detach().cpu().numpy().astype(np.float64) for k, v in state_dict.items()}


def _scaling(scaler, names):
    """(a, b) with scaled = raw * a + b, exactly as training/preprocess.MinMaxScaler."""
    index = [scaler["names"].index(n) for n in names]
    low, high = np.asarray(scaler["min"])[index], np.asarray(scaler["max"])[index]
    span = high - low
    a = np.where(span > 0, 2.0 / np.where(span > 0, span, 1.0), 0.0)
    return a, np.where(span > 0, -1.0 - low * a, 0.0)


def _gates(matrix, hidden, order):
    """torch's gate blocks (rows of `hidden`) in ONNX's order, with ONNX's direction axis in front."""
    return np.concatenate([matrix[k * hidden:(k + 1) * hidden] for k in order])[None]


# Each step is one fused ONNX GRU or LSTM node with a few around it: onnxruntime's cost is mostly per
# node, not per multiply. Everything linear is folded into the weights in float64 (the feature
# scaling into the recurrent layer's input weights, the low-pass and the joint scaling into the
# output Gemms), so the graph has no elementwise nodes left but one Sub.

def _thesis_step(g, w, features, a, b, state, rest, joint_scale, joint_offset):
    hidden = w["cell.weight_hh"].shape[1]
    h, c, position, velocity = g.split(state, [hidden, hidden, COORDS, COORDS])
    # torch: z = input([x_scaled, position + rest, velocity]); gates = W_ih z + b_ih + W_hh h + b_hh
    w_in, b_in = w["input.weight"], w["input.bias"]
    f = len(a)
    w_x, w_p, w_v = w_in[:, :f], w_in[:, f:f + COORDS], w_in[:, f + COORDS:]
    w_ih = w["cell.weight_ih"]
    weights = w_ih @ np.concatenate([w_x * a, w_p, w_v], axis=1)
    bias_in = w_ih @ (w_x @ b + w_p @ rest + b_in) + w["cell.bias_ih"]
    order = [0, 3, 1, 2]  # torch i f g o -> ONNX i o f c
    x = g.unsqueeze(g.op("Concat", features, position, velocity, axis=1))
    _, h_new, c_new = g.op("LSTM", x, g.const(_gates(weights, hidden, order), "w"),
                           g.const(_gates(w["cell.weight_hh"], hidden, order), "r"),
                           g.const(np.concatenate([_gates(bias_in, hidden, order), _gates(w["cell.bias_hh"], hidden, order)], axis=1), "b"),
                           "", g.unsqueeze(h), g.unsqueeze(c), outs=3, hidden_size=hidden)
    h_new, c_new = g.squeeze(h_new), g.squeeze(c_new)
    w_out, b_out = w["output.weight"].T, w["output.bias"]
    position_new = g.gemm(h_new, w_out, b_out - rest)  # y - rest
    g.gemm(h_new, w_out * joint_scale, (b_out * joint_scale) + joint_offset, out="joints")
    g.op("Concat", h_new, c_new, position_new, g.op("Sub", position_new, position), axis=1, out="state_out")


def _gru_step(g, w, features, a, b, state, rest, joint_scale, joint_offset):
    hidden = w["gru.weight_hh_l0"].shape[1]
    h, offset = g.split(state, [hidden, COORDS])
    w_ih = w["gru.weight_ih_l0"]
    order = [1, 0, 2]  # torch r z n -> ONNX z r h
    input_bias = w_ih @ b + w["gru.bias_ih_l0"]
    _, h_new = g.op("GRU", g.unsqueeze(features), g.const(_gates(w_ih * a, hidden, order), "w"),
                    g.const(_gates(w["gru.weight_hh_l0"], hidden, order), "r"),
                    g.const(np.concatenate([_gates(input_bias, hidden, order), _gates(w["gru.bias_hh_l0"], hidden, order)], axis=1), "b"),
                    "", g.unsqueeze(h), outs=2, hidden_size=hidden, linear_before_reset=1)  # torch's n gate
    h_new = g.squeeze(h_new)
    # offset_new = offset + share (target - offset) = [h_new, offset] @ [[W_out^T share], [diag(1 - share)]] + b_out share
    share = 1.0 / (1.0 + np.exp(-w["smoothing_logit"]))
    low_pass = np.concatenate([w["output.weight"].T * share, np.diag(1.0 - share)])
    carried = g.op("Concat", h_new, offset, axis=1)
    offset_new = g.gemm(carried, low_pass, w["output.bias"] * share)
    g.gemm(carried, low_pass * joint_scale, w["output.bias"] * share * joint_scale + rest * joint_scale + joint_offset, out="joints")
    g.op("Concat", h_new, offset_new, axis=1, out="state_out")


def state_size(checkpoint):
    return 2 * checkpoint["hidden"] + 2 * COORDS if checkpoint["kind"] == ThesisLSTM.kind else checkpoint["hidden"] + COORDS


def metadata(checkpoint, licence=LICENCE):
    scaler = checkpoint["scaler"]["joints"]
    low, high = np.asarray(scaler["min"]), np.asarray(scaler["max"])
    rest = (np.asarray(checkpoint["rest"], dtype=np.float64) + 1.0) / 2.0 * (high - low) + low
    architecture = ("LSTM(64) fed its previous position and velocity (Bogaers 2020), condition " + checkpoint["condition"]
                    if checkpoint["kind"] == ThesisLSTM.kind else
                    f"GRU({checkpoint['hidden']}) on {len(checkpoint['channels'])} channels with a learned output low-pass")
    return {
        "cadenza.format": str(FORMAT),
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
    rest = np.asarray(checkpoint["rest"], dtype=np.float64)
    joints_scaler = checkpoint["scaler"]["joints"]
    low, high = np.asarray(joints_scaler["min"]), np.asarray(joints_scaler["max"])
    step = {ThesisLSTM: _thesis_step, CadenzaGRU: _gru_step}[type(model)]
    step(g, w, "features", a, b, "state", rest, (high - low) / 2.0, low + (high - low) / 2.0)
    f, s = len(checkpoint["channels"]), state_size(checkpoint)
    graph = helper.make_graph(
        g.nodes, checkpoint["name"],
        [helper.make_tensor_value_info("features", TensorProto.FLOAT, [BATCH, f]),
         helper.make_tensor_value_info("state", TensorProto.FLOAT, [BATCH, s])],
        [helper.make_tensor_value_info("joints", TensorProto.FLOAT, [BATCH, COORDS]),
         helper.make_tensor_value_info("state_out", TensorProto.FLOAT, [BATCH, s])],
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
    shapes = {v.name: [d.dim_param or d.dim_value for d in v.type.tensor_type.shape.dim] for v in proto.graph.input}
    print(f"{args.out}: {args.out.stat().st_size} bytes, features {shapes['features']}, state {shapes['state']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
