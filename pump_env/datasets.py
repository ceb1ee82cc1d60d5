"""Labelled datasets of sensor windows, written to HDF5, read by torch.

``write_dataset(suite, split, path)`` runs every episode of a suite split with a policy
that only monitors, and stores, in one group named after the split:

* ``obs`` (W, window, channels) float32 — every observation window;
* ``fault_class`` (W,) int64, ``severity`` (W, groups) float64, ``t`` (W,) float64 — the
  labels at the end of each window (:mod:`faults.labels`);
* ``episode`` (W,) int64 — which episode each window belongs to;
* ``scenarios`` (E,) JSON strings — every episode's scenario, so any sample can be
  regenerated with ``env.reset(options={"scenario": json.loads(...)})``;
* attributes ``suite``, ``suite_hash``, ``split``, ``env_id``, ``groups``, ``channels``.

Writing is atomic and resumable: episodes go to ``PATH.partial`` (flushed after each one,
with the count of complete episodes in an attribute); only a complete file is renamed to
``PATH``. An interrupted run leaves ``PATH`` untouched, and the next run resumes from the
last complete episode. Episodes depend only on their seeds, so the file's contents are the
same whatever ``workers`` is.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import pathlib

import numpy as np
from tqdm import tqdm

from faults import GROUPS

from .benchmark.suites import suite as get_suite


def episode_windows(env_id: str, env_kwargs: dict, seed: int) -> dict:
    """Every window and label of the episode of ``seed`` under a monitoring-only policy."""
    import gymnasium as gym

    import pump_env  # noqa: F401  (registers the ids)

    env = gym.make(env_id, **env_kwargs).unwrapped
    obs, info = env.reset(seed=seed)
    scenario = info.pop("scenario")
    rows = [(obs, info)]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(0)
        rows.append((obs, info))
        done = terminated or truncated
    return {"obs": np.stack([o for o, _ in rows]).astype(np.float32),
            "fault_class": np.array([i["fault_class"] for _, i in rows], dtype=np.int64),
            "severity": np.stack([i["severity"] for _, i in rows]).astype(np.float64),
            "t": np.array([i["t"] for _, i in rows], dtype=np.float64),
            "scenario": json.dumps(scenario, sort_keys=True)}


def _work(args):
    return episode_windows(*args)


def write_dataset(suite_name: str, split_name: str, path, workers: int = 1,
                  limit: int | None = None, progress: bool = True) -> pathlib.Path:
    """Write the split's dataset to ``path`` (HDF5); returns the path."""
    import h5py

    suite = get_suite(suite_name)
    split = suite.split(split_name)
    if suite.env_id.endswith("Maintain-v1"):
        raise ValueError("datasets are written for the monitoring suites (detect-v1, diagnose-v1)")
    if workers < 1:
        raise ValueError(f"workers = {workers}: must be >= 1")
    path = pathlib.Path(path)
    if not path.parent.exists():
        raise ValueError(f"folder of {path} does not exist")
    seeds = list(split.seeds)[:limit]
    partial = path.with_name(path.name + ".partial")
    done = _resume_point(partial, suite.version_hash(), split_name)
    kwargs = split.env_kwargs()
    jobs = [(suite.env_id, kwargs, s) for s in seeds[done:]]
    with h5py.File(partial, "a") as f:
        grp = f.require_group(split_name)
        grp.attrs.update(suite=suite_name, suite_hash=suite.version_hash(), split=split_name,
                         env_id=suite.env_id, groups=json.dumps(GROUPS))
        bar = tqdm(total=len(seeds), initial=done, desc=f"dataset {suite_name}/{split_name}",
                   unit="episode", disable=not progress)
        pool = mp.get_context("spawn").Pool(workers) if workers > 1 else None
        try:
            results = pool.imap(_work, jobs) if pool else map(_work, jobs)
            for k, ep in enumerate(results, start=done):
                _append(grp, ep, k)
                grp.attrs["episodes_done"] = k + 1
                f.flush()
                bar.update()
        finally:
            if pool:
                pool.terminate()
            bar.close()
    os.replace(partial, path)
    return path


def _resume_point(partial: pathlib.Path, suite_hash: str, split: str) -> int:
    """Episodes already complete in ``partial`` (0, deleting it, if unreadable or other)."""
    import h5py

    if not partial.exists():
        return 0
    try:
        with h5py.File(partial, "a") as f:
            grp = f[split]
            if grp.attrs.get("suite_hash") != suite_hash:
                raise ValueError("another suite version")
            done = int(grp.attrs.get("episodes_done", 0))
            keep = int(np.count_nonzero(grp["episode"][:] < done)) if "episode" in grp else 0
            for name in ("obs", "fault_class", "severity", "t", "episode"):
                if name in grp:
                    grp[name].resize(keep, axis=0)
            if "scenarios" in grp:
                grp["scenarios"].resize(done, axis=0)
            return done
    except (OSError, KeyError, ValueError):
        partial.unlink()
        return 0


def _append(grp, ep: dict, index: int) -> None:
    import h5py

    n = ep["obs"].shape[0]
    columns = {"obs": ep["obs"], "fault_class": ep["fault_class"], "severity": ep["severity"],
               "t": ep["t"], "episode": np.full(n, index, dtype=np.int64)}
    for name, data in columns.items():
        if name not in grp:
            grp.create_dataset(name, data=data, maxshape=(None,) + data.shape[1:], chunks=True)
        else:
            ds = grp[name]
            ds.resize(ds.shape[0] + n, axis=0)
            ds[-n:] = data
    if "scenarios" not in grp:
        grp.create_dataset("scenarios", shape=(0,), maxshape=(None,), dtype=h5py.string_dtype())
    sc = grp["scenarios"]
    sc.resize(index + 1, axis=0)
    sc[index] = ep["scenario"]


class WindowDataset:
    """A ``torch.utils.data.Dataset`` over one split of a dataset file: items are
    ``(obs, fault_class)`` tensors (float32 (window, channels), int64)."""

    def __init__(self, path, split: str):
        import h5py

        with h5py.File(path, "r") as f:
            grp = f[split]
            self.obs = grp["obs"][:]
            self.fault_class = grp["fault_class"][:]
            self.severity = grp["severity"][:]
            self.scenarios = [s.decode() if isinstance(s, bytes) else s for s in grp["scenarios"][:]]
            self.suite = str(grp.attrs["suite"])
            self.suite_hash = str(grp.attrs["suite_hash"])

    def __len__(self) -> int:
        return self.obs.shape[0]

    def __getitem__(self, i):
        import torch

        return torch.from_numpy(self.obs[i]), torch.tensor(self.fault_class[i], dtype=torch.int64)
