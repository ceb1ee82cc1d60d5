"""Env episodes of a suite split recorded as a Minari dataset (offline RL, imitation).

``record_minari(suite, split, root)`` runs a behaviour policy (an agent of the evaluation
runner; by default one that only monitors, so every episode is flown to its end) over
the split's episodes in the native vector env and writes them with Minari's HDF5 storage:
per episode the observations (T + 1), actions, rewards, terminations, truncations and
the labels of every step as infos (``fault_class``, ``fault_active``, ``severity``,
``onset_time``, ``t``, ``cost``, ``solver_ok``, ``clipped``; T + 1 rows, the first from
the reset). Each episode's seed and scenario go in its metadata (``seed``,
``options/scenario`` as JSON), so ``env.reset(options={"scenario": json.loads(...)})``
replays it; the dataset's env spec carries the split's sampler, so
``dataset.recover_environment()`` builds the env that drew the episodes.

``root`` is a Minari datasets folder (made if missing): load with ``MINARI_DATASETS_PATH=root`` and
``minari.load_dataset(dataset_id)``. The dataset is built in a hidden folder beside its
final place and moved there only when complete; an existing dataset is never touched.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import pathlib
import shutil

import numpy as np
from tqdm import tqdm

from .benchmark.agents import load_agent
from .benchmark.runner import agent_view, drive, make_vector_env
from .benchmark.suites import suite as get_suite
from .envs import task_of

NAMESPACE = "pump-env"
#: Behaviour policy by default: monitor only (Detect/Diagnose) or never maintain.
DEFAULT_AGENT = {"detect": "never", "diagnose": "never", "maintain": "run-to-failure"}


def dataset_id(suite_name: str, split_name: str, agent_name: str) -> str:
    """``pump-env/SUITE-SPLIT-AGENT-v0``, with the agent's name reduced to [-_a-z0-9]."""
    tag = "".join(c if c.isalnum() or c in "-_" else "-" for c in agent_name.split("=", 1)[0].lower())
    return f"{NAMESPACE}/{suite_name}-{split_name}-{tag}-v0"


@contextlib.contextmanager
def _datasets_path(path: pathlib.Path):
    """Point Minari at ``path`` for the duration (it reads MINARI_DATASETS_PATH)."""
    before = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield
    finally:
        if before is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = before


class _Episodes:
    """Per-episode buffers filled by :func:`pump_env.benchmark.runner.drive`."""

    def __init__(self, seeds: list[int]):
        self.seeds = seeds
        self.rows: dict[int, dict] = {}

    @staticmethod
    def _labels(info: dict, i: int) -> dict:
        return {k: np.asarray(v[i]) for k, v in info.items() if not k.startswith("_") and k != "scenario"}

    def on_reset(self, first, obs, info):
        for i in range(min(len(obs), len(self.seeds) - first)):
            self.rows[first + i] = {"scenario": info["scenario"][i], "obs": [obs[i].copy()], "actions": [],
                                    "rewards": [], "terminations": [], "truncations": [],
                                    "infos": [self._labels(info, i)]}

    def on_step(self, first, live, actions, obs, reward, term, trunc, info, info_before):
        for i in live:
            row = self.rows[first + i]
            row["obs"].append(obs[i].copy())
            row["actions"].append(int(actions[i]))
            row["rewards"].append(float(reward[i]))
            row["terminations"].append(bool(term[i]))
            row["truncations"].append(bool(trunc[i]))
            row["infos"].append(self._labels(info, i))

    def buffers(self):
        from minari.data_collector import EpisodeBuffer

        for k in sorted(self.rows):
            row = self.rows.pop(k)
            infos = {key: np.stack([r[key] for r in row["infos"]]) for key in row["infos"][0]}
            yield EpisodeBuffer(id=k, seed=self.seeds[k],
                                options={"scenario": json.dumps(row["scenario"], sort_keys=True)},
                                observations=np.stack(row["obs"]), actions=np.array(row["actions"]),
                                rewards=row["rewards"], terminations=row["terminations"],
                                truncations=row["truncations"], infos=infos)


def _env_spec(env_id: str, split):
    """The registered spec with the split's sampler (or maintenance config) as plain JSON."""
    import gymnasium as gym

    kwargs = {k: dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v for k, v in split.env_kwargs().items()}
    return dataclasses.replace(gym.spec(env_id), kwargs=json.loads(json.dumps(kwargs)))


def record_minari(suite_name: str, split_name: str, root, agent_name: str | None = None,
                  limit: int | None = None, num_envs: int = 8, progress: bool = True) -> pathlib.Path:
    """Record ``agent_name``'s episodes on a suite split as a Minari dataset under ``root``;
    returns the dataset's folder. ``limit``: only the first N episodes of the split."""
    import minari

    suite = get_suite(suite_name)
    split = suite.split(split_name)
    agent_name = agent_name or DEFAULT_AGENT[task_of(suite.env_id)]
    if limit is not None and not 1 <= limit <= split.count:
        raise ValueError(f"limit must be in 1 .. {split.count} (episodes in {suite_name}/{split_name})")
    root = pathlib.Path(root)
    if not root.parent.is_dir():
        raise ValueError(f"the folder holding {root} does not exist")
    ident = dataset_id(suite_name, split_name, agent_name)
    final = root / ident
    if final.exists():
        raise ValueError(f"{final} already exists: remove it or choose another folder")
    agent = load_agent(agent_name, suite.env_id)
    seeds = list(split.seeds)[:limit]
    venv = make_vector_env(suite, split, min(num_envs, len(seeds)))
    episodes = _Episodes(seeds)
    with tqdm(total=len(seeds), desc=f"recording {agent_name} on {suite_name}/{split_name}",
              unit="episode", disable=not progress) as bar:
        drive(venv, agent, seeds, episodes.on_reset, episodes.on_step, bar,
              agent_view if suite.hidden_clock else None)
    root.mkdir(exist_ok=True)
    staging = root / f".{ident.replace('/', '_')}.partial"
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir()
    try:
        with _datasets_path(staging):
            spec = _env_spec(suite.env_id, split)
            minari.create_dataset_from_buffers(
                ident, list(episodes.buffers()), env=spec, eval_env=spec,
                algorithm_name=agent_name, author="pump-env", author_email="none",
                code_permalink="pump_env/minari_export.py", data_format="hdf5",
                description=f"{len(seeds)} episodes of {suite.env_id} from suite {suite_name} "
                            f"[{suite.version_hash()}] split {split_name}, behaviour policy {agent_name}; "
                            "episode metadata options/scenario replays each episode.")
        final.parent.mkdir(parents=True, exist_ok=True)
        for meta in staging.joinpath(NAMESPACE).iterdir():
            if meta.is_file() and not final.parent.joinpath(meta.name).exists():
                shutil.copy2(meta, final.parent / meta.name)
        os.replace(staging / ident, final)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return final
