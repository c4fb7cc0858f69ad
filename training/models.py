"""The gesture models, in PyTorch, in the training set's scaled units ([-1, 1], training/preprocess.py).

- `ThesisLSTM`: Bogaers (2020) section 3.3: a dense input layer with as many units as it has
  inputs, an LSTM of 64 units and a dense layer of 42 outputs. Each frame's input is the music
  features of one condition (`CONDITIONS`) and the motion features of section 3.2.2: the previous
  frame's output position and its velocity (the difference of the last two outputs), its own
  output fed back after the first frame (which gets a given pose and zero velocity).
- `CadenzaGRU`: the improved model. A GRU reads the engine's channels (train.py picks which: by
  default the 16 MFCCs and their deltas) and says where the body
  should be, as an offset from the rest pose; a learned per-coordinate low-pass carries the output
  there. No output is fed back into the network, so there is no loop that can settle into a
  frozen pose or drift away, and the low-pass bounds how fast the output can change (jerk). Trained
  free-running on 4 s windows from the rest pose (as the runtime starts), with noise on the inputs
  and losses on joint distance (APE), velocity, motion energy and posture (train.py).

Both step at the feature engine's 100 frames/s; `rest` is the training data's mean pose, scaled.
The ONNX graphs (training/onnx_export.py) redo the same arithmetic one frame at a time.
"""

import torch
from torch import nn

from .skeleton import COORDINATE_NAMES

COORDS = len(COORDINATE_NAMES)
MFCC = [f"mfcc_{i}" for i in range(16)] + [f"mfcc_delta_{i}" for i in range(16)]
CONDITIONS = {  # Bogaers (2020) table 3.5 in the feature engine's channel names
    "P": ["pitch"],
    "PB": ["pitch", "beat"],
    "PR": ["pitch", "rms"],
    "PBR": ["pitch", "beat", "rms"],
    "MFCC": MFCC,
    "ALL": MFCC + ["pitch", "beat", "rms"],  # the thesis's 35 (table 3.3)
}


class ThesisLSTM(nn.Module):
    kind = "thesis-lstm"

    def __init__(self, features: int, hidden: int = 64):
        super().__init__()
        inputs = features + 2 * COORDS
        self.input = nn.Linear(inputs, inputs)
        self.cell = nn.LSTMCell(inputs, hidden)
        self.output = nn.Linear(hidden, COORDS)
        self.hidden = hidden

    def step(self, x, state):
        """One frame: x (batch, features); state (h, c, position, velocity) -> (output, new state)."""
        h, c, position, velocity = state
        h, c = self.cell(self.input(torch.cat([x, position, velocity], dim=-1)), (h, c))
        y = self.output(h)
        return y, (h, c, y, y - position)

    def forward(self, x, first_pose):
        """x (batch, frames, features); first_pose (batch, 42) or (42,): the pose before frame 0."""
        batch = x.shape[0]
        zeros = x.new_zeros(batch, self.hidden)
        state = (zeros, zeros, first_pose.expand(batch, COORDS), x.new_zeros(batch, COORDS))
        outputs = []
        for t in range(x.shape[1]):
            y, state = self.step(x[:, t], state)
            outputs.append(y)
        return torch.stack(outputs, dim=1)


class CadenzaGRU(nn.Module):
    kind = "cadenza-gru"

    def __init__(self, features: int, hidden: int = 96, smoothing: float = 0.1):
        super().__init__()
        self.gru = nn.GRU(features, hidden, batch_first=True)
        self.output = nn.Linear(hidden, COORDS)
        # per coordinate, the share of the way to the target covered each frame (sigmoid of this)
        self.smoothing_logit = nn.Parameter(torch.full((COORDS,), float(torch.logit(torch.tensor(smoothing)))))
        self.hidden = hidden

    def forward(self, x, rest):
        """x (batch, frames, features) -> positions (batch, frames, 42), from the zero state: GRU
        state 0 and the output at `rest` (42,)."""
        targets = self.output(self.gru(x)[0])
        share = torch.sigmoid(self.smoothing_logit)
        offset = x.new_zeros(x.shape[0], COORDS)
        outputs = []
        for t in range(x.shape[1]):
            offset = offset + share * (targets[:, t] - offset)
            outputs.append(offset)
        return rest + torch.stack(outputs, dim=1)


def build(kind: str, features: int, hidden: int):
    return {ThesisLSTM.kind: ThesisLSTM, CadenzaGRU.kind: CadenzaGRU}[kind](features, hidden)

