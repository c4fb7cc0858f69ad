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
- cadenza-gru96: the thesis's MFCC condition's 32 channels, mfcc_0..15 and mfcc_delta_0..15
  (IMPROVED_CHANNELS; `--channels all` for every engine channel), random 4 s windows, batches of 16,
  Adam 1e-3, Gaussian noise (0.05) on the scaled features, free-running from the rest pose; the loss
  ignores a 0.5 s burn-in and sums 5 times the mean joint distance in metres (the card's APE;
  `--position-loss mse` for the scaled MSE), the MSE of 0.1 s displacements (velocity), the squared
  difference of each window's mean absolute 0.1 s displacement per coordinate from the truth's
  (motion energy: against the regression to a still pose) and 4 times the squared mean offset of
  each window from the training frames' per-joint geometric median (posture: a posture guessed from
  music alone does not carry over to new music, the motion around it does; `--center rest` pulls to
  the rest pose instead). Its rest pose and that median are taken over every training frame, the
  validation block included (training_frames; `--rest-from pieces` for only the frames it steps on):
  they are statistics of the training split, not something early stopping tunes. At most 150 epochs,
  patience 10 on the free-running validation segment's loss, the best epoch kept. `--channels all
  --position-loss mse --center rest --rest-from pieces` is the recipe before 2026-12-13
  (models/README.md compares).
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
IMPROVED_CHANNELS = CONDITIONS["MFCC"]  # 16 MFCCs and their deltas: the spectrum's shape, where on the keyboard the notes are
# The notes model: the cadenza-gru recipe on the channels the symbolic analysis of MIDI gives exactly
# as the audio analysis does, so it moves on every input; no absolute level (rms, loudness,
# envelope), so a quiet input moves it as a loud one.
NOTES = "cadenza-gru96-notes"
NOTE_CHANNELS = ["pitch", "voiced", "pitch_change", "onset", "onset_strength", "note_density", "beat", "beat_phase",
                 "beat_accent"]
POSITION_WEIGHT = 5.0  # the joint-distance term in metres, beside the scaled-unit terms
MODELS = [*THESIS, IMPROVED, NOTES]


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


def model_channels(name, features, channels=None):
    """The input channels of model `name`: its thesis condition; for cadenza-gru `channels`: "all"
    (every channel of the training set), a list or a comma-separated string of names, or by default
    IMPROVED_CHANNELS."""
    if name in THESIS:
        return CONDITIONS[THESIS[name]]
    if name == NOTES and channels is None:
        return list(NOTE_CHANNELS)
    if channels == "all":
        return list(features)
    if isinstance(channels, str):
        channels = [c.strip() for c in channels.split(",") if c.strip()]
    return list(channels or IMPROVED_CHANNELS)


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


def training_frames(data, mirrored=False):
    """Every frame (frames, 42) of the training split: the originals and their time-stretched copies,
    the validation block included, the mirrored copies only if `mirrored`; never a test frame."""
    frames = [y for record, _, y in data["segments"] if record["split"] == "train" and (mirrored or "mirror" not in record["variant"])]
    if not frames:
        raise SystemExit("the training set has no training segments")
    return np.concatenate(frames)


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


def joint_distance(a, b, half_span, eps=1e-8):
    """Mean Euclidean distance per joint and frame of scaled positions (..., 42), in metres / 1 (the
    scaled units' half span per coordinate makes it the card's APE, Hips included as 0)."""
    d = ((a - b) * half_span).unflatten(-1, (-1, 3))
    return torch.sqrt((d ** 2).sum(dim=-1) + eps).mean()


def improved_loss(model, x, y, rest, burn_in, lag, posture_weight=4.0, position="distance", half_span=None, center=None):
    """cadenza-gru's loss on free-running windows (see the module's doc); `position` "distance" (the
    mean joint distance in metres, POSITION_WEIGHT times; needs half_span, the joint scaler's
    (max - min) / 2) or "mse" (scaled units); the posture term pulls each window's mean to `center`
    (default `rest`)."""
    out = model(x, rest)[:, burn_in:]
    y = y[:, burn_in:]
    d_out, d_y = out[:, lag:] - out[:, :-lag], y[:, lag:] - y[:, :-lag]
    energy = (d_out.abs().mean(dim=1) - d_y.abs().mean(dim=1)) ** 2
    posture = (out - (rest if center is None else center)).mean(dim=1) ** 2
    if position == "mse":
        fit = torch.mean((out - y) ** 2)
    else:
        fit = POSITION_WEIGHT * joint_distance(out, y, half_span)
    return fit + torch.mean((d_out - d_y) ** 2) + torch.mean(energy) + posture_weight * torch.mean(posture)


def geometric_median(y, joint_scaler, iterations=100):
    """Per joint, the point with the least mean Euclidean distance (in metres) to the joint's
    positions in y (frames, 42, scaled units), by Weiszfeld's iteration from the coordinate-wise
    median; returned in scaled units (42,). The constant pose with the least APE on those frames."""
    low, high = np.asarray(joint_scaler["min"], dtype=np.float64), np.asarray(joint_scaler["max"], dtype=np.float64)
    metres = ((np.asarray(y, dtype=np.float64) + 1.0) / 2.0 * (high - low) + low).reshape(len(y), -1, 3)
    m = np.median(metres, axis=0)
    for _ in range(iterations):
        w = 1.0 / np.maximum(np.linalg.norm(metres - m, axis=-1, keepdims=True), 1e-9)
        m = (metres * w).sum(axis=0) / w.sum(axis=0)
    span = high - low
    return np.where(span > 0, 2.0 * (m.reshape(-1) - low) / np.where(span > 0, span, 1.0) - 1.0, 0.0)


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


def train(name, data, epochs=None, seed=0, mirrored=False, posture_weight=4.0, position_loss="distance", center="median",
          rest_from="training", channels=None, log=lambda line: print(line, flush=True)):
    """Trains model `name` on `data` (load_set); returns its checkpoint dict. cadenza-gru only:
    `position_loss` "distance" or "mse", `center` "median" (the training frames' per-joint geometric
    median) or "rest" for the posture term, `rest_from` "training" (every training frame,
    training_frames) or "pieces" (the frames its gradient steps see); the thesis models' rest is
    always the pieces' mean; `channels` see model_channels. ("mse", "rest", "pieces", "all") is the
    recipe of cadenza-gru96 before 2026-12-13."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    torch.set_num_threads(1)  # the machine is shared; the models are tiny
    fps = data["manifest"]["fps"]
    pieces, validation, held = validation_split(data, mirrored=mirrored, seed=seed)
    channels = model_channels(name, data["manifest"]["features"], channels)
    index = channel_index(data, channels)
    pieces = [(x[:, index], y) for x, y in pieces]
    validation = [(x[:, index], y) for x, y in validation]
    rest = torch.tensor(np.concatenate([y for _, y in pieces]).mean(axis=0), dtype=torch.float32)
    posture_center = None
    if name not in THESIS:
        if position_loss not in ("distance", "mse") or center not in ("median", "rest") or rest_from not in ("training", "pieces"):
            raise ValueError(f"unknown recipe {position_loss!r}, {center!r}, {rest_from!r}")
        frames = training_frames(data, mirrored) if rest_from == "training" else np.concatenate([y for _, y in pieces])
        rest = torch.tensor(frames.mean(axis=0), dtype=torch.float32)
        if center == "median":
            posture_center = torch.tensor(geometric_median(frames, data["scaler"]["joints"]), dtype=torch.float32)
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
        half_span = torch.tensor((np.asarray(data["scaler"]["joints"]["max"]) - np.asarray(data["scaler"]["joints"]["min"])) / 2.0,
                                 dtype=torch.float32)
        val_x, val_y = slices(validation, min(len(x) for x, _ in validation))
        max_epochs, patience, batch = epochs or 150, 10, 16

        def batches():
            x, y = random_windows(pieces, window, rng)
            return [(x[i:i + batch] + IMPROVED_NOISE * torch.randn_like(x[i:i + batch]), y[i:i + batch])
                    for i in range(0, len(x), batch)]

        def loss(m, x, y):
            return improved_loss(m, x, y, rest, burn_in, lag, posture_weight, position_loss, half_span, posture_center)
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
            "posture_weight": None if name in THESIS else posture_weight,
            "recipe": None if name in THESIS else {"position_loss": position_loss, "center": center, "rest_from": rest_from},
            "history": history, "train_seconds": round(time.perf_counter() - started, 1),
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
    parser.add_argument("--position-loss", choices=["distance", "mse"], default="distance",
                        help="cadenza-gru's position term: mean joint distance in metres (default) or scaled MSE")
    parser.add_argument("--center", choices=["median", "rest"], default="median",
                        help="where cadenza-gru's posture term pulls: the training frames' geometric median (default) or the rest pose")
    parser.add_argument("--rest-from", choices=["training", "pieces"], default="training",
                        help="cadenza-gru's rest pose and median from every training frame (default) or only those it steps on")
    parser.add_argument("--channels", help="cadenza-gru's inputs: 'all', or comma-separated channel names "
                                           "(default the thesis's MFCC condition: mfcc_0..15, mfcc_delta_0..15)")
    args = parser.parse_args(argv)
    data = load_set(args.dataset)
    if data["manifest"]["fps"] != 100:
        print(f"note: {args.dataset} is at {data['manifest']['fps']} frames/s; the runtime steps models at 100", file=sys.stderr)
    for name in args.models:
        checkpoint = train(name, data, args.epochs, args.seed, args.mirrored, args.posture_weight, args.position_loss,
                           args.center, args.rest_from,
                           args.channels)
        save_checkpoint(checkpoint, args.out / f"{name}.pt")
        print(f"{name}: {checkpoint['epochs']} epochs (best {checkpoint['best_epoch']}, validation "
              f"{checkpoint['best_validation']:.5f}) in {checkpoint['train_seconds']} s -> {args.out / (name + '.pt')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
