"""A torch 1-D CNN fault classifier trained on a suite's dataset, and its Diagnose agent.

The CNN classifies one 0.1 s window at a time (the class active in it). The agent
accumulates that evidence over the episode: for each fault class k a CUSUM (Page's test)
of the log-likelihood ratio of k against healthy, S_k <- max(0, S_k + log p_k - log p_0 -
``drift``), and it declares the class whose S_k first reaches ``threshold``. A jam of a
few windows and an erosion seen faintly in every window both add up; a transient that
looks like a fault for one window does not, as long as ``drift`` exceeds what healthy
windows give. The training data is the suite's train split: its episodes already vary
load profile, shaft speed (the governor band) and oil temperature, so the CNN sees the
operating envelope rather than one condition.

Checkpoint format (``torch.save`` of a dict, loaded with ``weights_only=True``):
``state_dict`` (the :class:`WindowCNN` weights), ``config`` (``channels``, ``window``,
``n_classes``, ``width``), ``suite`` and ``suite_hash`` (what it was trained on),
``class_names``, and the per-channel ``mean``/``std`` used to standardise inputs.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from faults import CLASS_NAMES
from pump_env.envs import task_of

from .alarms import episode_starts

#: Evidence accumulation defaults [nats], chosen on the val split of diagnose-v2.
DRIFT, THRESHOLD = 3.0, 10.0


class WindowCNN(nn.Module):
    """Conv1d over time (channels = sensors) -> global average pool -> class logits."""

    def __init__(self, channels: int, n_classes: int, width: int = 32):
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv1d(channels, width, 7, padding=3), nn.ReLU(),
            nn.Conv1d(width, width, 5, padding=2, stride=2), nn.ReLU(),
            nn.Conv1d(width, width, 5, padding=2, stride=2), nn.ReLU(),
            nn.AdaptiveAvgPool1d(1), nn.Flatten(), nn.Linear(width, n_classes))

    def forward(self, x):  # x: (B, window, channels)
        return self.net(x.transpose(1, 2))


def train_cnn(dataset, epochs: int = 5, batch_size: int = 256, lr: float = 2e-3, seed: int = 0,
              width: int = 32, progress: bool = True, stride: int = 1) -> dict:
    """Train on a :class:`pump_env.datasets.WindowDataset` (every ``stride``-th window:
    neighbouring 0.1 s windows of an episode are much alike); returns the checkpoint dict."""
    from tqdm import tqdm

    torch.manual_seed(seed)
    x = torch.from_numpy(dataset.obs)
    y = torch.from_numpy(dataset.fault_class)
    mean = x.mean(dim=(0, 1))
    std = x.std(dim=(0, 1)).clamp_min(1e-6)
    model = WindowCNN(x.shape[2], len(CLASS_NAMES), width)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    counts = torch.bincount(y, minlength=len(CLASS_NAMES)).float()
    weight = (counts.sum() / counts.clamp_min(1.0)) / len(CLASS_NAMES)
    loss_fn = nn.CrossEntropyLoss(weight=weight)
    gen = torch.Generator().manual_seed(seed)
    rows = torch.arange(0, x.shape[0], stride)
    for _ in tqdm(range(epochs), desc="training cnn", unit="epoch", disable=not progress):
        for idx in rows[torch.randperm(rows.numel(), generator=gen)].split(batch_size):
            opt.zero_grad()
            loss = loss_fn(model((x[idx] - mean) / std), y[idx])
            loss.backward()
            opt.step()
    return {"state_dict": model.state_dict(),
            "config": {"channels": int(x.shape[2]), "window": int(x.shape[1]),
                       "n_classes": len(CLASS_NAMES), "width": width},
            "class_names": list(CLASS_NAMES), "mean": mean, "std": std,
            "suite": dataset.suite, "suite_hash": dataset.suite_hash}


def _check_checkpoint(path, cfg: dict, model, mean, std) -> None:
    """Refuse a checkpoint whose normalisation does not fit its network's channels, whose
    scale is not positive, or whose numbers are not finite (it would score, or fail
    mid-run, instead of being refused)."""
    channels = cfg["channels"]
    for name, value in (("mean", mean), ("std", std)):
        if not isinstance(value, torch.Tensor) or value.shape[-1:] != (channels,) or value.numel() != channels:
            shape = tuple(value.shape) if isinstance(value, torch.Tensor) else type(value).__name__
            raise ValueError(f"cnn checkpoint {path!r}: {name} of shape {shape}; its network reads {channels} "
                             f"channels")
    if not bool(torch.all(std > 0)):
        raise ValueError(f"cnn checkpoint {path!r}: std holds values that are not positive")
    tensors = [mean, std] + list(model.state_dict().values())
    if not all(bool(torch.all(torch.isfinite(t))) for t in tensors if t.is_floating_point()):
        raise ValueError(f"cnn checkpoint {path!r}: holds numbers that are not finite (NaN or infinite)")


class CnnDiagnoser:
    """Diagnose-v3 agent (``cnn=CHECKPOINT``): declares the fault class whose accumulated
    evidence (the per-class CUSUM of the module docstring, ``drift`` and ``threshold`` in
    nats) first reaches ``threshold``; monitoring to the end is the healthy call."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, checkpoint: str, drift: float = DRIFT, threshold: float = THRESHOLD):
        if task_of(env_id) != "diagnose":
            raise ValueError("the cnn agent is a Diagnose baseline")
        try:
            ckpt = torch.load(checkpoint, weights_only=True)
            cfg = ckpt["config"]
            self.model = WindowCNN(cfg["channels"], cfg["n_classes"], cfg["width"])
            self.model.load_state_dict(ckpt["state_dict"])
        except FileNotFoundError:
            raise ValueError(f"cnn checkpoint {checkpoint!r}: no such file") from None
        except Exception as err:  # torch's unpickler and state-dict loading raise many kinds
            raise ValueError(f"cnn checkpoint {checkpoint!r}: not a pump-env CNN checkpoint "
                             f"({type(err).__name__}: {str(err).splitlines()[0][:120]})") from None
        self.model.eval()
        self.mean, self.std = ckpt.get("mean"), ckpt.get("std")
        _check_checkpoint(checkpoint, cfg, self.model, self.mean, self.std)
        self.drift, self.threshold = drift, threshold
        self._evidence = None

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        with torch.no_grad():
            logp = torch.log_softmax(self.model((torch.from_numpy(obs) - self.mean) / self.std), dim=1).numpy()
        ratio = logp[:, 1:] - logp[:, :1] - self.drift  # each fault class against healthy
        first = episode_starts(info)
        if self._evidence is None or self._evidence.shape != ratio.shape:
            self._evidence = np.zeros_like(ratio)
        self._evidence = np.maximum(0.0, np.where(first[:, None], 0.0, self._evidence) + ratio)
        best = self._evidence.argmax(axis=1)
        sure = self._evidence[np.arange(best.size), best] >= self.threshold
        return np.where(sure, best + 1, 0).astype(np.int64)


def train_command(args) -> str:
    """``pump-env train cnn``: write a dataset of the split (or read ``--data``), train,
    save the checkpoint to ``--out``; the line to print."""
    import pathlib
    import tempfile

    from pump_env.datasets import WindowDataset, write_dataset

    if args.data:
        data = WindowDataset(pathlib.Path(args.data), args.split)
    else:  # a temporary file, read into memory and deleted (keep one with `pump-env dataset`)
        with tempfile.TemporaryDirectory() as tmp:
            path = write_dataset(args.suite, args.split, pathlib.Path(tmp) / "train.h5",
                                 workers=args.workers, limit=args.limit)
            data = WindowDataset(path, args.split)
    ckpt = train_cnn(data, epochs=args.epochs, seed=args.seed, stride=args.stride)
    tmp = pathlib.Path(str(args.out) + ".tmp")
    torch.save(ckpt, tmp)
    tmp.replace(args.out)
    return (f"wrote {args.out} (trained on {ckpt['suite']} [{ckpt['suite_hash']}] {args.split}); "
            f"score it with: pump-env evaluate cnn={args.out} --suite {args.suite} --split test")
