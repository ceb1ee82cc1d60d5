"""Labelled datasets of sensor windows, written to HDF5, read by torch.

``write_dataset(suite, split, path)`` runs every episode of a suite split with a policy
that only monitors, and stores, in one group named after the split:

* ``obs`` (W, window, channels) float32 — every observation window;
* ``fault_class`` (W,) int64, ``severity`` (W, groups) float64, ``t`` (W,) float64 — the
  labels at the end of each window (:mod:`faults.labels`);
* ``episode`` (W,) int64 — which episode each window belongs to;
* ``cost`` (W,) float64, ``solver_ok`` (W,) bool, ``clipped`` (W,) int64 — the step
  info the labels do not give, so that the file can stand in for the simulator
  (``gym.make(id, episodes=PATH)``, :class:`pump_env.envs.replay.Recording`);
* ``scenarios`` (E,) JSON strings — every episode's scenario, so any sample can be
  regenerated with ``env.reset(options={"scenario": json.loads(...)})``;
* attributes ``suite``, ``suite_hash``, ``model_version`` (:data:`pump_env.versions.MODEL_VERSION`),
  ``split``, ``env_id``, ``groups``, ``sampler`` (the split's sampler config, JSON),
  ``sampler_class`` (its class, :meth:`pump_env.sampler.SamplerConfig.class_name`: a
  subclass such as ``agents.augment.RetimedEdges`` replays as itself),
  ``channels`` and ``class_names`` (JSON lists), ``sample_rate`` [Hz], ``format`` (4).

:func:`load_arrays` gives a split as plain arrays in one call, writing it first if needed.

Writing is atomic and resumable: episodes go to ``PATH.partial`` (flushed after each one,
with the count of complete episodes in an attribute); only a complete file is renamed to
``PATH``. An interrupted run leaves ``PATH`` untouched, and the next run resumes from the
last complete episode. Episodes depend only on their seeds, so the file's contents are the
same whatever ``workers`` is, and with ``backend="ray"`` (batches of episodes as Ray
tasks, each stepping its batch through the native vector env: :mod:`pump_env.distributed`).
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing as mp
import os
import pathlib
import shutil
import warnings

import numpy as np
from tqdm import tqdm

from faults import CLASS_NAMES, GROUPS, PISTON_CLASS_NAMES

from .benchmark.suites import suite as get_suite
from .envs import task_of
from .sensors import CHANNELS, DEFAULT_CHANNELS
from .envs.replay import (COLUMNS, FORMAT, episode_checksum, json_attr, open_dataset, read_checked, scenario_key,
                          stale_recording)
from .versions import MODEL_VERSION


#: The per-window columns of a split's group.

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
            "severity": np.stack([i["severity"] for _, i in rows]).astype(np.float64),
            **{k: np.array([i[k] for _, i in rows], dtype=dtype) for k, dtype in _INFO_COLUMNS.items()},
            "scenario": scenario_key(scenario)}


#: Columns of a step's info that :func:`episode_windows` keeps, with their dtypes.
_INFO_COLUMNS = {"fault_class": np.int64, "t": np.float64, "cost": np.float64, "solver_ok": np.bool_,
                 "clipped": np.int64}


def episode_batch(env_id: str, env_kwargs: dict, seeds) -> list[dict]:
    """:func:`episode_windows` of each seed, stepped together through the native vector env
    (the batched integrator; the same arrays, bit for bit: the vector env equals the scalar
    envs)."""
    from .vector import VECTOR_ENVS

    seeds = [int(s) for s in seeds]
    venv = VECTOR_ENVS[env_id](num_envs=len(seeds), **env_kwargs)
    obs, info = venv.reset(seed=seeds)
    scenarios = [scenario_key(r) for r in info["scenario"]]
    steps = [(obs, info)]
    end = np.full(len(seeds), -1)
    while (end < 0).any():
        obs, _, terminated, truncated, info = venv.step(np.zeros(len(seeds), dtype=np.int64))
        steps.append((obs, info))
        end = np.where((end < 0) & (terminated | truncated), len(steps), end)
    out = []
    for i, scenario in enumerate(scenarios):
        rows = steps[:end[i]]
        out.append({"obs": np.stack([o[i] for o, _ in rows]).astype(np.float32),
                    "severity": np.stack([inf["severity"][i] for _, inf in rows]).astype(np.float64),
                    **{k: np.array([inf[k][i] for _, inf in rows], dtype=dtype) for k, dtype in _INFO_COLUMNS.items()},
                    "scenario": scenario})
    return out


def _work(args):
    return episode_windows(*args)


def _one_thread():
    """Worker initialiser: one compiled thread per worker process (the workers already use
    every core; nested thread pools would only fight over them)."""
    import numba

    numba.set_num_threads(1)


def write_dataset(suite_name: str, split_name: str, path, workers: int = 1,
                  limit: int | None = None, progress: bool = True, backend: str = "local",
                  address: str | None = None, batch: int = 8) -> pathlib.Path:
    """Write the split's dataset to ``path`` (HDF5); returns the path. ``backend``:
    ``"local"`` (``workers`` processes, one episode per job) or ``"ray"`` (``batch``
    episodes per Ray task, on the cluster at ``address`` or, without one, on a Ray
    instance started here with ``workers`` CPUs)."""
    import h5py

    suite = get_suite(suite_name)
    split = suite.split(split_name)
    if task_of(suite.env_id) == "maintain":
        raise ValueError("datasets are written for the monitoring suites (detect-v2, diagnose-v2)")
    if workers < 1:
        raise ValueError(f"workers = {workers}: must be >= 1")
    if backend not in ("local", "ray"):
        raise ValueError(f"backend {backend!r}: allowed local, ray")
    if isinstance(batch, bool) or not isinstance(batch, int) or not 1 <= batch <= 1024:
        raise ValueError(f"batch = {batch!r}: allowed 1 .. 1024 episodes per Ray task")
    if limit is not None and limit < 1:
        raise ValueError(f"limit = {limit}: must be >= 1 (or none for the whole split)")
    path = pathlib.Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"folder of {path} does not exist")
    if path.is_dir():
        raise ValueError(f"{path} is a folder: give the dataset file's name")
    if not os.access(path.parent, os.W_OK):
        raise ValueError(f"folder of {path} is not writable")
    seeds = list(split.seeds)[:limit]
    partial = path.with_name(path.name + ".partial")
    with _Lock(path.with_name(path.name + ".lock")):
        run = _ray_runner(address, workers, batch) if backend == "ray" else _local_runner(workers)
        return _write(suite, split_name, split, seeds, path, partial, run, progress)


def _local_runner(workers: int):
    """Episodes of ``jobs`` in order, from ``workers`` local processes (or this one)."""
    @contextlib.contextmanager
    def run(jobs):
        pool = mp.get_context("spawn").Pool(workers, initializer=_one_thread) if workers > 1 else None
        try:
            yield pool.imap(_work, jobs) if pool else map(_work, jobs)
        finally:
            if pool:
                pool.terminate()
    return run


def _ray_runner(address: str | None, workers: int, batch: int):
    """Episodes of ``jobs`` in order, ``batch`` per Ray task (:func:`episode_batch`)."""
    from .distributed import ordered_results

    @contextlib.contextmanager
    def run(jobs):
        tasks = [(jobs[0][0], jobs[0][1], [s for _, _, s in jobs[k:k + batch]])
                 for k in range(0, len(jobs), batch)]
        yield (ep for episodes in ordered_results(episode_batch, tasks, address, workers) for ep in episodes)
    return run


class _Lock:
    """An exclusive lock beside the output: an OS lock (``flock``) on a lock file that holds
    the writer's pid. A second writer of the same file is refused, naming the first; the
    kernel releases a killed writer's lock, so the next writer takes it without guessing
    from pids. The file is unlinked while still locked, and a writer that locked a file
    since unlinked tries again, so two writers never hold it at once."""

    def __init__(self, path: pathlib.Path):
        self.path = path
        self.fd: int | None = None

    def __enter__(self):
        import fcntl

        for _ in range(100):
            fd = os.open(self.path, os.O_CREAT | os.O_RDWR, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                raise ValueError(f"another pump-env dataset (pid {holder}) is writing this file "
                                 f"({self.path.name}); wait for it to finish") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the file was unlinked by the writer before us: lock the new one
                os.close(fd)
                continue
            os.ftruncate(fd, 0)
            os.write(fd, str(os.getpid()).encode())
            self.fd = fd
            return self
        raise ValueError(f"cannot take the lock {self.path}")

    def __exit__(self, *exc):
        self.path.unlink(missing_ok=True)  # still locked: a writer waiting on it will see it gone
        os.close(self.fd)
        self.fd = None


def _write(suite, split_name, split, seeds, path, partial, run, progress) -> pathlib.Path:
    """Write (or resume) ``partial`` up to ``seeds`` and rename it to ``path``."""
    import h5py

    suite_name = suite.name
    done = _resume_point(partial, suite.version_hash(), split_name, len(seeds))
    kwargs = split.env_kwargs()
    jobs = [(suite.env_id, kwargs, s) for s in seeds[done:]]
    with h5py.File(partial, "a") as f:
        grp = f.require_group(split_name)
        grp.attrs.update(suite=suite_name, suite_hash=suite.version_hash(), model_version=MODEL_VERSION,
                         split=split_name, env_id=suite.env_id, groups=json.dumps(GROUPS), format=FORMAT,
                         sampler=json.dumps(split.config.asdict()),  # key order: draw order
                         sampler_class=type(split.config).class_name(),
                         channels=json.dumps(list(split.channels)), fidelity=split.fidelity,
                         class_names=json.dumps(list(CLASS_NAMES if split.fidelity == "mean"
                                                     else PISTON_CLASS_NAMES)),
                         sample_rate=float(split.config.output_rate))
        bar = tqdm(total=len(seeds), initial=done, desc=f"dataset {suite_name}/{split_name}",
                   unit="episode", disable=not progress)
        try:
            with run(jobs) as results:
                for k, ep in enumerate(results, start=done):
                    _check_room(partial, ep, k)
                    _append(grp, ep, k)
                    grp.attrs["episodes_done"] = k + 1
                    f.flush()
                    bar.update()
        finally:
            bar.close()
    os.replace(partial, path)
    return path


def _trim(grp, episodes: int) -> None:
    """Keep the first ``episodes`` episodes of a split's group (windows and scenarios)."""
    keep = int(np.count_nonzero(grp["episode"][:] < episodes)) if "episode" in grp else 0
    for name in COLUMNS:
        if name in grp:
            grp[name].resize(keep, axis=0)
    for name in ("scenarios", "checksums"):
        if name in grp:
            grp[name].resize(episodes, axis=0)
    grp.attrs["episodes_done"] = episodes


def _resume_point(partial: pathlib.Path, suite_hash: str, split: str, wanted: int) -> int:
    """Episodes already complete in ``partial``, at most ``wanted`` (the file is trimmed to
    them: windows of an unfinished episode, or beyond a smaller limit); 0, deleting the
    file, if it holds another suite, split, model or format, or cannot be read (a writer
    killed before its first flush leaves a truncated file: nothing to resume). A file
    another program has open (HDF5's file lock refuses it) is kept as it is, and the run
    refused with a message saying so."""
    import h5py

    if not partial.exists():
        return 0
    try:
        with h5py.File(partial, "a") as f:
            grp = f[split]
            if grp.attrs.get("suite_hash") != suite_hash or stale_recording(grp.attrs, partial):
                raise ValueError("another suite, model version or file format")
            done = min(int(grp.attrs.get("episodes_done", 0)), wanted)
            _trim(grp, done)
            return done
    except OSError as err:
        if "unable to lock file" in str(err).lower():  # HDF5: another process has it open
            raise ValueError(f"cannot resume {partial}: another program has it open ({err}); it is kept as "
                             "it is: close that program and run again") from None
        warnings.warn(f"{partial} cannot be read ({err}): starting the split over", stacklevel=3)
        partial.unlink()
        return 0
    except (KeyError, ValueError):
        partial.unlink()
        return 0


#: Free space [bytes] kept beyond an episode's arrays (twice their size) before it is
#: appended: HDF5 itself, failing a write on a full disk, crashes the process
#: (a segmentation fault after its errno-28 error) and may leave the partial unreadable.
ROOM_MARGIN = 8 * 2**20


def _check_room(partial: pathlib.Path, ep: dict, index: int) -> None:
    """Refuse to append episode ``index`` unless the partial's disk has room for it, so
    that a full disk ends the run with a message and the partial intact (resumable)."""
    need = 2 * sum(v.nbytes for v in ep.values() if isinstance(v, np.ndarray)) + ROOM_MARGIN
    free = shutil.disk_usage(partial.parent).free
    if free < need:
        raise ValueError(f"disk full: {free / 2**20:.1f} MiB free beside {partial}, episode {index} needs about "
                         f"{need / 2**20:.1f} MiB; the {index} episodes written are kept there: free some space and "
                         "run the same command again to resume")


def _append(grp, ep: dict, index: int) -> None:
    import h5py

    n = ep["obs"].shape[0]
    columns = {**{k: ep[k] for k in COLUMNS if k != "episode"}, "episode": np.full(n, index, dtype=np.int64)}
    for name, data in columns.items():
        if name not in grp:
            grp.create_dataset(name, data=data, maxshape=(None,) + data.shape[1:], chunks=True)
        else:
            ds = grp[name]
            ds.resize(ds.shape[0] + n, axis=0)
            ds[-n:] = data
    for name, value in (("scenarios", ep["scenario"]), ("checksums", episode_checksum(columns, ep["scenario"]))):
        if name not in grp:
            grp.create_dataset(name, shape=(0,), maxshape=(None,), dtype=h5py.string_dtype())
        grp[name].resize(index + 1, axis=0)
        grp[name][index] = value


def _split_of(f, path, split: str):
    if split not in f:
        raise ValueError(f"{path} has no split {split!r}; splits: {list(f)}")
    return f[split]


class WindowDataset:
    """A ``torch.utils.data.Dataset`` over one split of a dataset file: items are
    ``(obs, fault_class)`` tensors (float32 (window, channels), int64)."""

    def __init__(self, path, split: str):
        with open_dataset(path) as f:
            grp = _split_of(f, path, split)
            stale = stale_recording(grp.attrs, path)
            if stale:
                raise ValueError(stale)
            d = read_checked(grp, path)
            self.obs, self.fault_class, self.severity = d["obs"], d["fault_class"], d["severity"]
            self.scenarios = d["scenarios"]
            self.suite = str(grp.attrs["suite"])
            self.suite_hash = str(grp.attrs["suite_hash"])

    def __len__(self) -> int:
        return self.obs.shape[0]

    def __getitem__(self, i):
        import torch

        return torch.from_numpy(self.obs[i]), torch.tensor(self.fault_class[i], dtype=torch.int64)


def load_arrays(suite_name: str, split_name: str, path=None, workers: int = 1, limit: int | None = None,
                progress: bool = True):
    """``(X, y, groups, meta)`` of a split in one call: ``X`` (W, window, channels) float32
    windows, ``y`` (W,) int64 fault class, ``groups`` (W,) int64 episode index (keep an
    episode's windows on one side of a split: GroupKFold), ``meta`` a dict of channel
    names and units, class names, sample rate [Hz], suite, suite hash and model version,
    episodes.

    Reads ``path`` (default ``~/.cache/pump-env/datasets/SUITE-SPLIT-HASH-MODELVERSION[-LIMIT].h5``,
    or ``$PUMP_ENV_CACHE``), writing it first with :func:`write_dataset` if it is not
    there. Scaled channels are multiples of ``meta["nominal"]`` (SI).
    """
    from dynamics.layout import SIGNAL_SPECS

    suite = get_suite(suite_name)
    if path is None:
        base = pathlib.Path(os.environ.get("PUMP_ENV_CACHE", pathlib.Path.home() / ".cache" / "pump-env"))
        name = f"{suite_name}-{split_name}-{suite.version_hash()}-{MODEL_VERSION}" \
            + (f"-{limit}" if limit else "") + ".h5"
        path = base / "datasets" / name
        path.parent.mkdir(parents=True, exist_ok=True)
    path = pathlib.Path(path)
    if not path.exists():
        write_dataset(suite_name, split_name, path, workers=workers, limit=limit, progress=progress)
    with open_dataset(path) as f:
        grp = _split_of(f, path, split_name)
        if grp.attrs.get("suite_hash") != suite.version_hash():
            raise ValueError(f"{path} holds suite {grp.attrs.get('suite')} [{grp.attrs.get('suite_hash')}], "
                             f"not {suite_name} [{suite.version_hash()}]: write it again")
        stale = stale_recording(grp.attrs, path)
        if stale:
            raise ValueError(stale)
        d = read_checked(grp, path)
        x, y, groups = d["obs"], d["fault_class"], d["episode"]
        channels = json_attr(grp, "channels", path) if "channels" in grp.attrs else list(DEFAULT_CHANNELS)
        meta = {"channels": channels,
                "units": [SIGNAL_SPECS[CHANNELS[c].signal][0] for c in channels],
                "nominal": [CHANNELS[c].nominal for c in channels],
                "class_names": json_attr(grp, "class_names", path) if "class_names" in grp.attrs
                else list(CLASS_NAMES),
                "sample_rate": float(grp.attrs.get("sample_rate", 1000.0)),
                "suite": str(grp.attrs["suite"]), "suite_hash": str(grp.attrs["suite_hash"]),
                "model_version": str(grp.attrs["model_version"]),
                "split": split_name, "episodes": int(grp.attrs["episodes_done"]), "path": str(path)}
    return x, y, groups, meta
