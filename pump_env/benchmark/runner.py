"""The evaluation runner: an agent on a suite split, scored by :mod:`.metrics`.

Agents are objects with ``act(obs, info) -> actions`` over a batch of sub-envs (``obs``
(N, ...) and the vector env's info arrays). They are found by name among the built-in
baselines (:data:`BASELINES`) or loaded from ``"module:callable"``, a factory called with
the env id, so a user scores their own agent without editing pump-env.

Diagnose is scored against the class of each whole episode (:func:`faults.episode_class`);
an episode monitored to its end counts as declared healthy, one ended by a solver
failure as undeclared (wrong).
"""

from __future__ import annotations

import importlib
import importlib.util
import math

import numpy as np
from tqdm import tqdm

from faults import CLASS_NAMES, PHYSICAL, GammaDegradation, episode_class

from ..envs.maintain import FLIGHT_HOURS, MaintainConfig
from ..scenarios import from_dict
from ..vector import VECTOR_ENVS
from . import metrics
from .suites import suite as get_suite

BASELINES = {
    "threshold": "agents.detectors:ThresholdDetector",
    "cusum": "agents.detectors:CusumDetector",
    "never": "agents.detectors:NeverAlarm",
    "run-to-failure": "agents.maintenance:RunToFailure",
    "fixed-interval": "agents.maintenance:FixedInterval",
    "condition-based": "agents.maintenance:ConditionBased",
}
#: Wear severity at which the Maintain BIT's case drain passes its 1.5 L/min limit (from
#: the fault-signature table: slipper 1.14 L/min at 0.5 and 1.96 at 1; piston 1.56 at 1).
FAILURE_SEVERITY = {"slipper-wear": 0.72, "piston-wear": 0.95}


def load_agent(name: str, env_id: str):
    """A built-in baseline by name, ``cnn=CHECKPOINT`` (a trained classifier, Diagnose),
    ``ppo=MODEL.zip`` (a trained PPO policy), or ``module:callable`` called with ``env_id``."""
    if name.startswith("ppo="):
        from agents.rl import PpoAgent

        return PpoAgent(name.split("=", 1)[1], env_id)
    if name.startswith("cnn="):
        if not env_id.endswith("Diagnose-v1"):
            raise ValueError("the cnn agent is a Diagnose-v1 baseline")
        from agents.classifiers import CnnDiagnoser

        return CnnDiagnoser(name.split("=", 1)[1])
    target = BASELINES.get(name, name)
    if ":" not in target:
        raise ValueError(f"unknown agent {name!r}: built-ins are {', '.join(BASELINES)}, "
                         "or give module:callable or path/to/file.py:callable")
    module, attr = target.rsplit(":", 1)
    try:
        factory = getattr(_import_agent_module(module), attr)
    except (ImportError, AttributeError, OSError, SyntaxError) as err:
        raise ValueError(f"cannot load agent {target!r}: {err}") from None
    return factory(env_id)


def _import_agent_module(module: str):
    """An agent's module: a file path ending in ``.py`` (imported from that file), or a
    module name, found first in the current folder. Either way it is code that runs."""
    import pathlib
    import sys

    if module.endswith(".py"):
        path = pathlib.Path(module)
        if not path.is_file():
            raise ImportError(f"no file {module}")
        spec = importlib.util.spec_from_file_location(path.stem, path)
        loaded = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(loaded)
        return loaded
    if "" not in sys.path and str(pathlib.Path.cwd()) not in sys.path:
        sys.path.insert(0, str(pathlib.Path.cwd()))  # as `python -c` would: the user's folder
    return importlib.import_module(module)


def first_onset(record: dict) -> float:
    """The first fault onset [s] of a scenario record (NaN if healthy)."""
    starts = [a for ev in from_dict(record).fault_events() for a, _ in ev.intervals()]
    return min(starts) if starts else math.nan


def episode_class_of(record: dict) -> int:
    """The class of the whole episode of a scenario record (:func:`faults.episode_class`)."""
    scenario = from_dict(record)
    return episode_class(scenario.fault_events(), scenario.duration)


def _useful_life_left(config: MaintainConfig, pump_seed: int, age_h: float) -> float:
    """Hours the replaced pump still had before its wear would have failed the BIT."""
    horizon = np.arange(age_h, age_h + 20_000.0, 10.0)
    left = []
    for kind, limit in FAILURE_SEVERITY.items():
        rate = config.wear_rates.get(kind)
        if rate:
            level = GammaDegradation(kind, rate, config.rate_cv, config.shape_per_hour).level(pump_seed, horizon)
            hit = np.flatnonzero(level >= min(limit, PHYSICAL[kind].max_severity))
            left.append(horizon[hit[0]] - age_h if hit.size else horizon[-1] - age_h)
    return float(min(left)) if left else 0.0


def drive(venv, agent, seeds, on_reset, on_step, bar=None) -> None:
    """Run one episode per seed through ``venv``, ``venv.num_envs`` at a time, ``agent``
    acting; finished sub-envs are held at action 0 and left out of the callbacks.

    ``on_reset(first, obs, info)`` gets each chunk's reset (sub-env i is episode
    ``first + i``); ``on_step(first, live, actions, obs, reward, terminated, truncated,
    info, info_before)`` every step, ``live`` the sub-envs still in their episode.
    """
    seeds = list(seeds)
    n = venv.num_envs
    for first in range(0, len(seeds), n):
        chunk = seeds[first:first + n]
        obs, info = venv.reset(seed=chunk + [chunk[-1]] * (n - len(chunk)))
        on_reset(first, obs, info)
        done = np.arange(n) >= len(chunk)
        while not done.all():
            actions = np.where(done, 0, agent.act(obs, info))
            info_before = info
            obs, reward, term, trunc, info = venv.step(actions)
            live = np.flatnonzero(~done)
            on_step(first, live, actions, obs, reward, term, trunc, info, info_before)
            done[live] |= term[live] | trunc[live]
        if bar is not None:
            bar.update(len(chunk))


def make_vector_env(suite, split, num_envs: int):
    """The native vector env of ``suite`` on ``split``, at most one sub-env per episode."""
    n = max(1, min(num_envs, split.count))
    return VECTOR_ENVS[suite.env_id](num_envs=n, **split.env_kwargs())


def evaluate(agent_name: str, suite_name: str, split_name: str, num_envs: int = 8,
             progress: bool = True) -> dict:
    """Run ``agent_name`` over every episode of a split; metrics and per-episode records."""
    suite = get_suite(suite_name)
    split = suite.split(split_name)
    agent = load_agent(agent_name, suite.env_id)
    seeds = list(split.seeds)
    venv = make_vector_env(suite, split, num_envs)
    maintain = suite.env_id.endswith("Maintain-v1")
    records: list[dict] = []

    def on_reset(first, obs, info):
        records.extend({"seed": s, "scenario": info["scenario"][i], "return": 0.0, "steps": 0,
                        "replacements": []} for i, s in enumerate(seeds[first:first + venv.num_envs]))

    def on_step(first, live, actions, obs, reward, term, trunc, info, info_before):
        for i in live:
            rec = records[first + i]
            rec["return"] += float(reward[i])
            rec["steps"] += 1
            if maintain and actions[i] == 2:
                rec["replacements"].append(float(info_before["t"][i]) / 3600.0)
            if term[i] or trunc[i]:
                rec.update(terminated=bool(term[i]), action=int(actions[i]), t=float(info["t"][i]),
                           fault_class=int(info["fault_class"][i]))

    with tqdm(total=len(seeds), desc=f"{agent_name} on {suite_name}/{split_name}", unit="episode",
              disable=not progress) as bar:
        drive(venv, agent, seeds, on_reset, on_step, bar)
    return {"agent": agent_name, "suite": suite_name, "split": split_name,
            "suite_hash": suite.version_hash(), "episodes": len(records),
            "metrics": _score(suite.env_id, split, records), "records": _plain(records)}


def _score(env_id: str, split, records: list[dict]) -> dict:
    if env_id.endswith("Detect-v1"):
        onset = [first_onset(r["scenario"]) for r in records]
        alarm = [r["t"] if r["terminated"] and r["action"] == 1 else math.nan for r in records]
        return metrics.detection_metrics(onset, alarm, [r["t"] for r in records])
    if env_id.endswith("Diagnose-v1"):
        # a declaration ends the episode; monitoring to the end is the healthy call; a solver
        # failure leaves no declaration
        declared = [r["action"] - 1 if r["terminated"] and r["action"] >= 1 else -1 if r["terminated"] else 0
                    for r in records]
        ttd = [r["t"] if d >= 0 else math.nan for r, d in zip(records, declared)]
        truth = [episode_class_of(r["scenario"]) for r in records]
        out = metrics.diagnosis_metrics(truth, declared, ttd, len(CLASS_NAMES))
        out["confusion_rows"] = list(CLASS_NAMES)  # true class
        out["confusion_columns"] = list(CLASS_NAMES) + ["undeclared"]  # declared class
        return out
    cfg = split.config
    thrown = []
    for r in records:
        seed = r["scenario"]["pump_seed"]
        thrown.append([_useful_life_left(cfg, seed, age) for age in r["replacements"]])
    return metrics.maintenance_metrics([-r["return"] for r in records],
                                       [r["steps"] * FLIGHT_HOURS for r in records],
                                       [int(r["terminated"]) for r in records], thrown)


def _plain(records: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "scenario"} | {"scenario_name": r["scenario"].get("name", "")}
            for r in records]
