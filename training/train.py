"""Trains the gesture models on a training set, on CPU, seeded; checkpoints go to build/models/.

    python3 -m training.train                           # the six thesis conditions and cadenza-gru96
    python3 -m training.train thesis-lstm64-PBR --epochs 3 --dataset build/dataset/pianist

(in the toolchain root: `tools/cadenza exec python3 -m training.train ...`). The training set's
`train` segments are split once more: one 10 s block of the take's own (un-augmented) train frames,
chosen with the seed, is held out for validation (early stopping), and every training frame within
`gap` seconds of it, in every augmented copy, is left out; the `test` segments are never seen here.

The mirrored copies are left out unless `--mirrored`: the music of a mirrored copy is the
original's, so a model that hears only music is asked for two different poses at once and learns
their average (a symmetric pose, left and right motion cancelling). The time-stretched copies are
used.

- thesis-lstm64-COND (Bogaers 2020, 3.3.2): 1 s slices (the manifest's slice length), batches of
  32, Adam 1e-3, MSE, its own output fed back from the second frame (the first gets the ground
  truth of the frame before the slice, velocity 0), at most 50 epochs, early stopping with
  patience 5 on the validation slices, the best epoch kept.
- cadenza-gru96: random 4 s windows, batches of 16, Adam 1e-3, Gaussian noise (0.05) on the scaled
  features, free-running from the rest pose; the loss ignores a 0.5 s burn-in and sums position
  MSE, the MSE of 0.1 s displacements (velocity), the squared difference of each window's mean
  absolute 0.1 s displacement per coordinate from the truth's (motion energy: against the
  regression to a still mean pose) and 4 times the squared mean offset of each window from the
  rest pose (posture: a posture guessed from music alone does not carry over to new music, the
  motion around it does; the weight was chosen on the validation block among 0, 1, 4 and 10). At
  most 150 epochs, patience 10 on the free-running validation segment's loss, the best epoch kept.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

from .atomic import replacing
from .gaps import runs
from .models import CONDITIONS, CadenzaGRU, ThesisLSTM, build

REPO = Path(__file__).resolve().parent.parent
THESIS = {f"thesis-lstm64-{c}": c for c in CONDITIONS}
IMPROVED = "cadenza-gru96"
IMPROVED_HIDDEN = 96
IMPROVED_NOISE = 0.05
MODELS = [*THESIS, IMPROVED]


def load_set(dataset: Path):
    """{'manifest', 'scaler', 'segments': [(record, x (frames, channels), y (frames, 42))]} of a training set."""
    dataset = Path(dataset)
    if not (dataset / "frames.npz").exists():
        raise SystemExit(f"{dataset} holds no training set (frames.npz): run `python3 -m training.dataset pianist` on the host")
    manifest = json.loads((dataset / "manifest.json").read_text())
    scaler = json.loads((dataset / "scaler.json").read_text())
    with np.load(dataset / "frames.npz") as frames:
        x, y, ids = frames["x"], frames["y"], frames["segment"]
    segments = [(record, x[ids == i], y[ids == i]) for i, record in enumerate(manifest["segments"])]
    return {"dir": dataset, "manifest": manifest, "scaler": scaler, "segments": segments}


def source_times(record, frames):
    """Source seconds of each frame of a segment (augmented copies map back through their stretch)."""
    start, end = record["source_seconds"]
    return start + np.arange(frames) * (end - start) / frames


def model_channels(name, features):
    """The input channels of model `name`: its thesis condition, or every channel of the training set."""
    return CONDITIONS[THESIS[name]] if name in THESIS else list(features)


def validation_split(data, gap=1.0, mirrored=False, seed=0):
    """(train pieces, validation pieces, validation source seconds): see the module's doc."""
    train = [s for s in data["segments"] if s[0]["split"] == "train" and (mirrored or "mirror" not in s[0]["variant"])]
    originals = [s for s in train if s[0]["variant"] == "original"]
    if len(originals) < 2:
        raise SystemExit("the training set has too few training segments to hold one out for validation")
    longest = max(len(x) for _, x, _ in originals)
    candidates = [s for s in originals if len(s[1]) == longest]
    held = candidates[np.random.default_rng(seed).integers(len(candidates))]
    lo, hi = held[0]["source_seconds"]
    pieces = []
    for record, x, y in train:
        if record["take"] != held[0]["take"]:
            pieces.append((x, y))
            continue
        t = source_times(record, len(x))
        keep = (t < lo - gap) | (t >= hi + gap)
        pieces += [(x[a:b], y[a:b]) for a, b in runs(keep)]
    return pieces, [(held[1], held[2])], [lo, hi]


def channel_index(data, channels):
    names = data["manifest"]["features"]
    missing = [c for c in channels if c not in names]
    if missing:
        raise SystemExit(f"the training set has no channel(s) {', '.join(missing)}")
    return [names.index(c) for c in channels]


def slices(pieces, frames):
    """Non-overlapping windows of `frames` frames (x, y stacked) from each piece."""
    xs, ys = [], []
    for x, y in pieces:
        for start in range(0, len(x) - frames + 1, frames):
            xs.append(x[start:start + frames])
            ys.append(y[start:start + frames])
    return torch.tensor(np.array(xs)), torch.tensor(np.array(ys))


def thesis_loss(model, x, y):
    """MSE of the free-running output over frames 1.. of each slice, fed the truth of frame 0."""
    return torch.mean((model(x[:, 1:], y[:, 0]) - y[:, 1:]) ** 2)


def improved_loss(model, x, y, rest, burn_in, lag, posture_weight=4.0):
    out = model(x, rest)[:, burn_in:]
    y = y[:, burn_in:]
    d_out, d_y = out[:, lag:] - out[:, :-lag], y[:, lag:] - y[:, :-lag]
    energy = (d_out.abs().mean(dim=1) - d_y.abs().mean(dim=1)) ** 2
    posture = (out - rest).mean(dim=1) ** 2
    return (torch.mean((out - y) ** 2) + torch.mean((d_out - d_y) ** 2) + torch.mean(energy)
            + posture_weight * torch.mean(posture))


def random_windows(pieces, frames, rng):
    """About one window per `frames` training frames, each a random crop of a long enough piece."""
    long_enough = [p for p in pieces if len(p[0]) >= frames]
    weights = np.array([len(p[0]) for p in long_enough], dtype=float)
    count = max(1, int(weights.sum() // frames))
    xs, ys = [], []
    for i in rng.choice(len(long_enough), size=count, p=weights / weights.sum()):
        x, y = long_enough[i]
        start = rng.integers(0, len(x) - frames + 1)
        xs.append(x[start:start + frames])
        ys.append(y[start:start + frames])
    return torch.tensor(np.array(xs)), torch.tensor(np.array(ys))


def train(name, data, epochs=None, seed=0, mirrored=False, posture_weight=4.0, log=lambda line: print(line, flush=True)):
    """Trains model `name` on `data` (load_set); returns its checkpoint dict."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    torch.set_num_threads(1)  # the machine is shared; the models are tiny
    fps = data["manifest"]["fps"]
    pieces, validation, held = validation_split(data, mirrored=mirrored, seed=seed)
    channels = model_channels(name, data["manifest"]["features"])
    index = channel_index(data, channels)
    pieces = [(x[:, index], y) for x, y in pieces]
    validation = [(x[:, index], y) for x, y in validation]
    rest = torch.tensor(np.concatenate([y for _, y in pieces]).mean(axis=0), dtype=torch.float32)
    if name in THESIS:
        model, kind = build(ThesisLSTM.kind, len(channels), 64), ThesisLSTM.kind
        frames = data["manifest"]["slice_frames"] + 1
        train_x, train_y = slices(pieces, frames)
        val_x, val_y = slices(validation, frames)
        max_epochs, patience, batch = epochs or 50, 5, 32

        def batches():
            order = torch.randperm(len(train_x))
            return [(train_x[order[i:i + batch]], train_y[order[i:i + batch]]) for i in range(0, len(order), batch)]

        loss = thesis_loss
    else:
        model, kind = build(CadenzaGRU.kind, len(channels), IMPROVED_HIDDEN), CadenzaGRU.kind
        window, burn_in, lag = 4 * fps, fps // 2, max(1, fps // 10)
        val_x, val_y = slices(validation, min(len(x) for x, _ in validation))
        max_epochs, patience, batch = epochs or 150, 10, 16

        def batches():
            x, y = random_windows(pieces, window, rng)
            return [(x[i:i + batch] + IMPROVED_NOISE * torch.randn_like(x[i:i + batch]), y[i:i + batch])
                    for i in range(0, len(x), batch)]

        def loss(m, x, y):
            return improved_loss(m, x, y, rest, burn_in, lag, posture_weight)
    if len(val_x) == 0:
        raise SystemExit("the validation block is shorter than one training window")
    optimiser = torch.optim.Adam(model.parameters(), lr=1e-3)
    best, best_state, best_epoch, history, started = float("inf"), None, 0, [], time.perf_counter()
    for epoch in range(1, max_epochs + 1):
        model.train()
        train_losses = []
        for x, y in batches():
            optimiser.zero_grad()
            value = loss(model, x, y)
            value.backward()
            optimiser.step()
            train_losses.append(value.item())
        model.eval()
        with torch.no_grad():
            val = loss(model, val_x, val_y).item()
        history.append({"epoch": epoch, "train": float(np.mean(train_losses)), "validation": val})
        log(f"{name} epoch {epoch}: train {history[-1]['train']:.5f} validation {val:.5f}")
        if val < best:
            best, best_epoch = val, epoch
            best_state = {k: v.clone() for k, v in model.state_dict().items()}
        elif epoch - best_epoch >= patience:
            break
    model.load_state_dict(best_state)
    with torch.no_grad():  # free-running from the rest pose over the whole block, as the runtime runs
        validation_mse = float(np.mean([torch.mean((model(torch.tensor(x[None]), rest)[0] - torch.tensor(y)) ** 2).item()
                                        for x, y in validation]))
    still = float(np.mean([np.mean((y - rest.numpy()) ** 2) for _, y in validation]))
    log(f"{name}: free-running validation MSE {validation_mse:.5f} (the rest pose standing still: {still:.5f})")
    return {"name": name, "kind": kind, "hidden": model.hidden, "channels": channels,
            "condition": THESIS.get(name), "state_dict": model.state_dict(), "rest": rest,
            "dataset": _relative(data["dir"]),
            "fps": fps, "feature_schema": data["manifest"]["feature_schema"], "scaler": data["scaler"],
            "validation_seconds": held, "mirrored": mirrored, "seed": seed, "epochs": len(history), "best_epoch": best_epoch,
            "best_validation": best, "validation_mse": validation_mse, "validation_mse_rest_pose": still,
            "posture_weight": posture_weight if name == IMPROVED else None, "history": history, "train_seconds": round(time.perf_counter() - started, 1),
            "takes": data["manifest"]["takes"]}


def _relative(path):
    path = Path(path).resolve()
    return str(path.relative_to(REPO) if path.is_relative_to(REPO) else path)


def load_model(checkpoint):
    """(model in eval mode, checkpoint dict) of a checkpoint file or dict."""
    if not isinstance(checkpoint, dict):
        checkpoint = torch.load(checkpoint, weights_only=False)
    model = build(checkpoint["kind"], len(checkpoint["channels"]), checkpoint["hidden"])
    model.load_state_dict(checkpoint["state_dict"])
    return model.eval(), checkpoint


def save_checkpoint(checkpoint, path):
    with replacing(path, ".pt") as temporary:
        torch.save(checkpoint, temporary)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    parser.add_argument("models", nargs="*", choices=MODELS, default=MODELS, metavar="MODEL",
                        help=f"which to train (default all: {', '.join(MODELS)})")
    parser.add_argument("--dataset", type=Path, default=REPO / "build" / "dataset" / "pianist")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "models")
    parser.add_argument("--epochs", type=int, help="at most this many epochs (default 50 thesis, 150 cadenza)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--mirrored", action="store_true", help="train on the mirrored copies too")
    parser.add_argument("--posture-weight", type=float, default=4.0, help="cadenza-gru's posture loss weight (default 4)")
    args = parser.parse_args(argv)
    data = load_set(args.dataset)
    if data["manifest"]["fps"] != 100:
        print(f"note: {args.dataset} is at {data['manifest']['fps']} frames/s; the runtime steps models at 100", file=sys.stderr)
    for name in args.models:
        checkpoint = train(name, data, args.epochs, args.seed, args.mirrored, args.posture_weight)
        save_checkpoint(checkpoint, args.out / f"{name}.pt")
        print(f"{name}: {checkpoint['epochs']} epochs (best {checkpoint['best_epoch']}, validation "
              f"{checkpoint['best_validation']:.5f}) in {checkpoint['train_seconds']} s -> {args.out / (name + '.pt')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
