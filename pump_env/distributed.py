"""Scale-out on Ray: batches of episodes (datasets) and shards of a split (evaluation) as
Ray tasks, their results gathered in submission order, so a run on a cluster writes exactly
what a run on one core writes.

Without an address a Ray instance is started in this process with the given number of
CPUs (Ray's embedded default); with ``address`` (``"auto"``, ``"ray://HOST:10001"`` or
``"HOST:6379"``) the run joins that cluster. Every node needs pump-env installed (the
tasks import it by name) and, for an agent or recording given by a relative path, the
same file at the same path under the driver's working folder (a shared file system), or
an absolute path. Needs the ``distributed`` extra (``pip install 'pump-env[distributed]'``).

What crosses the network per task: the task's arguments (env id, the split's env kwargs
as plain data, the seeds: about 2 kB) and its result (a dataset episode of 60 s is 600
windows of 100 x 5 float32 plus labels, about 1.3 MB; an evaluation shard's records, about
1 kB per episode).
"""

from __future__ import annotations

import collections
import os
from typing import Callable, Iterable, Iterator


def _ray():
    try:
        import ray
    except ImportError:
        raise ValueError("backend ray needs Ray: pip install 'pump-env[distributed]'") from None
    return ray


def connect(address: str | None = None, num_cpus: int | None = None):
    """The ``ray`` module, connected: to the cluster at ``address``, to the instance this
    process already started, or to a new local one with ``num_cpus`` CPUs."""
    ray = _ray()
    if not ray.is_initialized():
        if address is not None:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    return ray


def _run(fn: Callable, args: tuple, cwd: str):
    """Inside a task: one compiled thread (the task is one CPU of Ray's), the driver's
    working folder where this node has it, then ``fn(*args)``."""
    import numba

    numba.set_num_threads(1)
    if os.path.isdir(cwd):
        os.chdir(cwd)
    return fn(*args)


def ordered_results(fn: Callable, tasks: Iterable[tuple], address: str | None = None,
                    num_cpus: int | None = None) -> Iterator:
    """``fn(*args)`` for each ``args`` of ``tasks``, run as Ray tasks of one CPU each,
    yielded in the order of ``tasks``; at most twice the cluster's CPUs in flight, so the
    driver holds a bounded number of results."""
    ray = connect(address, num_cpus)
    remote = ray.remote(num_cpus=1)(_run)
    window = max(2, 2 * int(ray.cluster_resources().get("CPU", 1)))
    cwd = os.getcwd()
    pending: collections.deque = collections.deque()
    todo = iter(tasks)
    for args in todo:
        pending.append(remote.remote(fn, tuple(args), cwd))
        if len(pending) >= window:
            break
    while pending:
        result = ray.get(pending.popleft())
        for args in todo:  # keep the window full
            pending.append(remote.remote(fn, tuple(args), cwd))
            break
        yield result


def rllib_env(env_id: str, env_config: dict | None = None):
    """The env ``env_id`` for RLlib: made with ``env_config`` as its keyword arguments (for
    instance a suite split's ``env_kwargs()``), its window observation flattened to one
    vector (RLlib's default encoders take 1-D or image observations)."""
    import gymnasium as gym

    import pump_env  # noqa: F401  (registers the ids)

    return gym.wrappers.FlattenObservation(gym.make(env_id, **dict(env_config or {})))


def register_rllib_envs() -> list[str]:
    """Register every PumpHealth env with Ray Tune's registry (``ray.tune.register_env``),
    under its Gymnasium id, so ``PPOConfig().environment("PumpHealth/Detect-v3",
    env_config=...)`` builds it through :func:`rllib_env`; returns the ids."""
    import functools

    import gymnasium as gym
    from ray.tune import register_env

    import pump_env  # noqa: F401

    ids = [name for name in gym.registry if name.startswith("PumpHealth/")]
    for env_id in ids:
        register_env(env_id, functools.partial(rllib_env, env_id))
    return ids
