"""The evaluation runner: an agent on a suite split, scored by :mod:`.metrics`.

Agents come from the plug-in layer (:mod:`.agents`): built-in baselines by name, trained
ones as ``NAME=MODEL``, a user's as ``module:callable`` or ``file.py:callable``.

Detect is scored per fault event from the alarms the agent raised, Diagnose from the
declaration (its class and time) against the faults present when it was made, Maintain
from costs and the life left in each replaced pump — by the rules the environments pay
(:mod:`pump_env.envs.tasks`). Every result carries what computed it: the agent's version
and model files (:func:`.agents.agent_version`, :func:`.agents.model_files`), the suite
hash, and the model and metrics versions (:mod:`pump_env.versions`).
"""

from __future__ import annotations

import math

import numpy as np
from tqdm import tqdm

from faults import (CLASS_NAMES, CLASS_OF, PHYSICAL, PISTON_CLASS_NAMES, GammaDegradation, class_up_to,
                    episode_class, first_onsets, group_of, one_piston_until)

from ..envs import task_of
from ..envs.maintain import FLIGHT_HOURS, MaintainConfig, pump_seed
from ..envs.monitor import DECISION_DT
from ..scenarios import from_dict
from ..vector import VECTOR_ENVS
from . import metrics
from .curves import operating_curve
from ..versions import METRICS_VERSION, MODEL_VERSION
from .agents import agent_version, load_agent, model_files
from .suites import suite as get_suite

#: Wear severity at which the Maintain BIT's case drain passes its 1.5 L/min limit (from
#: the fault-signature table: slipper 1.14 L/min at 0.5 and 1.96 at 1; piston 1.56 at 1).
FAILURE_SEVERITY = {"slipper-wear": 0.72, "piston-wear": 0.95}


def fault_intervals(record: dict) -> list[tuple[float, float]]:
    """Every fault event's (start, end) [s] of a scenario record."""
    return [iv for ev in from_dict(record).fault_events() for iv in ev.intervals()]


def detection_outcomes(records: list[dict], scenarios: list[dict]) -> list[dict]:
    """Each Detect record's :func:`.metrics.score_alarms` outcome, with each event's kind
    (its class name, :data:`faults.CLASS_NAMES`), ``scenarios`` the episodes' scenario
    records in the same order."""
    out = []
    for r, sc in zip(records, scenarios):
        events = from_dict(sc).fault_events()
        spans = [(iv, CLASS_NAMES[CLASS_OF[group_of(ev)]]) for ev in events for iv in ev.intervals()]
        out.append(metrics.score_alarms([iv for iv, _ in spans], r["alarms"], r["t"], [k for _, k in spans]))
    return out


def diagnosis_truth(record: dict, t_decision: float) -> tuple[int, int, float]:
    """Of a scenario record: the class of the whole episode (:func:`faults.episode_class`),
    the class present up to ``t_decision`` [s] (Diagnose's judge of a declaration made
    then) and the first fault onset [s] (NaN if healthy), from one parse of the record."""
    scenario = from_dict(record)
    events = scenario.fault_events()
    onsets = first_onsets(events)
    first = float(onsets.min()) if np.isfinite(onsets).any() else math.nan
    return (episode_class(events, scenario.duration),
            int(class_up_to(onsets[None, :], [t_decision], one_piston_until(events))[0]), first)


def useful_life_left(config: MaintainConfig, seed: int, age_h: float) -> float:
    """Hours the pump of wear seed ``seed``, replaced at ``age_h``, still had before its
    wear would have failed the BIT."""
    horizon = np.arange(age_h, age_h + 20_000.0, 10.0)
    left = []
    for kind, limit in FAILURE_SEVERITY.items():
        rate = config.wear_rates.get(kind)
        if rate:
            level = GammaDegradation(kind, rate, config.rate_cv, config.shape_per_hour).level(seed, horizon)
            hit = np.flatnonzero(level >= min(limit, PHYSICAL[kind].max_severity))
            left.append(horizon[hit[0]] - age_h if hit.size else horizon[-1] - age_h)
    return float(min(left)) if left else 0.0


def agent_view(info: dict) -> dict:
    """What an agent is told besides the observation on a suite that hides the clock
    (benchmark v3): which sub-envs begin an episode with this decision, nothing else (no
    mission time, no labels). An agent that needs the time since the start counts its
    own steps (:class:`agents.alarms.EpisodeClock`)."""
    return {"episode_start": np.asarray(info["t"]) <= 1.5 * DECISION_DT}


def drive(venv, agent, seeds, on_reset, on_step, bar=None, view=None) -> None:
    """Run one episode per seed through ``venv``, ``venv.num_envs`` at a time, ``agent``
    acting on each observation and ``view(info)`` (default: the env's whole step info);
    finished sub-envs are held at action 0 and left out of the callbacks.

    ``on_reset(first, obs, info)`` gets each chunk's reset (sub-env i is episode
    ``first + i``); ``on_step(first, live, actions, obs, reward, terminated, truncated,
    info, info_before)`` every step, ``live`` the sub-envs still in their episode.
    """
    seeds = list(seeds)
    n = venv.num_envs
    view = view or (lambda info: info)
    for first in range(0, len(seeds), n):
        chunk = seeds[first:first + n]
        obs, info = venv.reset(seed=chunk + [chunk[-1]] * (n - len(chunk)))
        on_reset(first, obs, info)
        done = np.arange(n) >= len(chunk)
        while not done.all():
            chosen = np.asarray(agent.act(obs, view(info)))
            if chosen.shape != (n,):  # a scalar or a column would broadcast into a wrong run
                raise ValueError(f"the agent returned actions of shape {chosen.shape}: give one per sub-env, "
                                 f"shape ({n},)")
            actions = np.where(done, 0, chosen)
            info_before = info
            obs, reward, term, trunc, info = venv.step(actions)
            live = np.flatnonzero(~done)
            on_step(first, live, actions, obs, reward, term, trunc, info, info_before)
            done[live] |= term[live] | trunc[live]
        if bar is not None:
            bar.update(len(chunk))


def make_vector_env(suite, split, num_envs: int, episodes=None):
    """The native vector env of ``suite`` on ``split``, at most one sub-env per episode;
    with ``episodes`` (a dataset file of the split, ``PATH::SPLIT``) replayed from it."""
    n = max(1, min(num_envs, split.count))
    if episodes is not None:
        return VECTOR_ENVS[suite.env_id](num_envs=n, episodes=episodes)
    return VECTOR_ENVS[suite.env_id](num_envs=n, **split.env_kwargs())


def evaluate(agent_name: str, suite_name: str, split_name: str, num_envs: int = 8,
             progress: bool = True, episodes=None, backend: str = "local", address: str | None = None,
             workers: int = 1, fresh: int | None = None, nonce: int = 0) -> dict:
    """Run ``agent_name`` over every episode of a split; metrics and per-episode records.
    ``episodes``: a dataset file of the split (``pump-env dataset``) to replay instead of
    simulating (Detect and Diagnose: observations do not depend on actions, so the
    result is the same, bit for bit); it must hold the split's episodes and today's model.
    ``backend="ray"``: each group of ``num_envs`` episodes is a Ray task (on the cluster at
    ``address``, or on a local instance of ``workers`` CPUs), each with its own agent; the
    groups are those a local run steps together, so the records are the same.
    ``fresh`` = N: instead of the split's fixed seeds, N episodes of a fresh sample of its
    distribution, the seed block ``nonce`` names (:meth:`.suites.Split.fresh`; the
    result's ``fresh`` says which), to check that a score holds beyond the fixed seeds.
    The result's ``intervals`` give each headline number with its 95 % interval
    (:func:`intervals`); a Detect agent that exposes its ``alarm_score`` also gets its
    ``operating_curve`` (:mod:`.curves`)."""
    suite = get_suite(suite_name)
    split = suite.split(split_name)
    if fresh is not None:
        if episodes is not None:
            raise ValueError("fresh draws are simulated: a dataset file holds the split's fixed seeds only "
                             "(give fresh or episodes, not both)")
        split = split.fresh(fresh, nonce)
    agent = load_agent(agent_name, suite.env_id)  # a bad spec fails here, before any work
    # what acts, read as it is loaded (a model file replaced during the run is not taken for it)
    acting = {"agent_version": agent_version(agent_name),
              "model_files": model_files(agent_name, task=task_of(suite.env_id))}
    seeds = list(split.seeds)
    if episodes is not None:
        episodes = _checked_recording(suite, split, split_name, episodes)
    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ValueError(f"num_envs = {num_envs!r}: give a whole number >= 1 of sub-envs")
    if backend not in ("local", "ray"):
        raise ValueError(f"backend {backend!r}: allowed local, ray")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers = {workers!r}: give a whole number >= 1 of Ray CPUs")
    n = max(1, min(num_envs, split.count))
    with tqdm(total=len(seeds), desc=f"{agent_name} on {suite_name}/{split_name}", unit="episode",
              disable=not progress) as bar:
        if backend == "local":
            records = episode_records(agent_name, suite_name, split_name, seeds, n, episodes, bar, agent)
        else:
            from ..distributed import ordered_results

            shards = [(agent_name, suite_name, split_name, seeds[k:k + n], n, episodes)
                      for k in range(0, len(seeds), n)]
            records = []
            for shard in ordered_results(episode_records, shards, address, workers):
                records += shard
                bar.update(len(shard))
    drawn = {} if fresh is None else {"fresh": {"nonce": nonce, "first_seed": split.first_seed, "count": split.count}}
    task = task_of(suite.env_id)
    scored = score(task, split, records)
    curve = {}
    if task == "detect" and records and all("scores" in r for r in records):
        curve = {"operating_curve": operating_curve([(fault_intervals(r["scenario"]), r["decisions"], r["scores"],
                                                      r["t"]) for r in records])}
    return {"agent": agent_name, **acting, "suite": suite_name, "split": split_name, **drawn,
            "suite_hash": suite.version_hash(), "model_version": MODEL_VERSION, "metrics_version": METRICS_VERSION,
            "episodes": len(records), "metrics": scored, "intervals": intervals(task, records, scored),
            **curve, "records": _plain(records)}


def episode_records(agent_name: str, suite_name: str, split_name: str, seeds, num_envs: int,
                    episodes=None, bar=None, agent=None) -> list[dict]:
    """The runner's record of each episode of ``seeds`` (``agent``, or a fresh
    ``agent_name``, acting; ``num_envs`` sub-envs stepped together; replayed from
    ``episodes`` if given)."""
    suite = get_suite(suite_name)
    split = suite.split(split_name)
    agent = load_agent(agent_name, suite.env_id) if agent is None else agent
    venv = make_vector_env(suite, split, num_envs, episodes)
    task = task_of(suite.env_id)
    records: list[dict] = []

    def on_reset(first, obs, info):
        records.extend({"seed": s, "scenario": info["scenario"][i], "return": 0.0, "steps": 0,
                        "alarms": [], "replacements": [], "up": False}
                       for i, s in enumerate(seeds[first:first + venv.num_envs]))

    def on_step(first, live, actions, obs, reward, term, trunc, info, info_before):
        scores = getattr(agent, "alarm_score", None)  # the statistic of the act just taken
        for i in live:
            rec = records[first + i]
            rec["return"] += float(reward[i])
            rec["steps"] += 1
            t_decision = float(info_before["t"][i])
            if task == "detect":
                if actions[i] == 1 and not rec["up"]:
                    rec["alarms"].append(t_decision)
                rec["up"] = bool(actions[i] == 1)
                if scores is not None:
                    rec.setdefault("decisions", []).append(t_decision)
                    rec.setdefault("scores", []).append(float(scores[i]))
            if task == "maintain" and actions[i] == 2:
                rec["replacements"].append(t_decision / 3600.0)
            if term[i] or trunc[i]:
                rec.update(terminated=bool(term[i]), action=int(actions[i]), t=float(info["t"][i]),
                           t_decision=t_decision, solver_ok=bool(info["solver_ok"][i]))

    drive(venv, agent, seeds, on_reset, on_step, bar, agent_view if suite.hidden_clock else None)
    return records


def _checked_recording(suite, split, split_name: str, episodes) -> str:
    """``PATH::SPLIT`` of a dataset file that holds ``split`` as today's model computes it."""
    import json
    import pathlib

    from ..envs.replay import open_dataset, stale_recording

    path, _, name = str(episodes).partition("::")
    name = name or split_name
    if task_of(suite.env_id) == "maintain":
        raise ValueError("episodes: Maintain is not replayed (its observations depend on the actions)")
    if not pathlib.Path(path).is_file():
        raise ValueError(f"episodes: no dataset file {path!r}")
    try:
        with open_dataset(path) as f:
            if name not in f:
                raise ValueError(f"{path} has no split {name!r}")
            attrs = dict(f[name].attrs)
    except ValueError as err:
        raise ValueError(f"episodes: {err}") from None
    if {"sampler", "channels"} - set(attrs):
        raise ValueError(f"episodes: {path}::{name} is not a pump-env split recording (no sampler or channels)")
    if json.loads(attrs["sampler"]) != json.loads(json.dumps(split.config.asdict())) or \
            json.loads(attrs["channels"]) != list(split.channels) or \
            int(attrs.get("episodes_done", 0)) < split.count:
        raise ValueError(f"episodes: {path}::{name} does not hold the whole {split_name} split of "
                         f"{suite.name}")
    stale = stale_recording(attrs, path)
    if stale:
        raise ValueError(f"episodes: {stale}")
    return f"{path}::{name}"


def score(task: str, split, records: list[dict]) -> dict:
    """A split's metrics from the runner's per-episode records."""
    if task == "detect":
        return metrics.detection_metrics(detection_outcomes(records, [r["scenario"] for r in records]))
    if task == "diagnose":
        truth, judged, declared, delay = [], [], [], []
        for r in records:
            whole, then, onset = diagnosis_truth(r["scenario"], r["t_decision"])
            if not r["solver_ok"]:
                d, j = -1, whole
            elif r["terminated"]:  # a declaration, judged at its decision time
                d, j = r["action"], then
            else:  # monitored to the end: the healthy call, judged on the whole episode
                d, j = 0, whole
            truth.append(whole)
            judged.append(j)
            declared.append(d)
            delay.append(r["t_decision"] - onset if d > 0 else math.nan)
        names = PISTON_CLASS_NAMES if max(truth + judged + declared) >= len(CLASS_NAMES) else CLASS_NAMES
        out = metrics.diagnosis_metrics(truth, declared, delay, len(names), judged)
        out["confusion_rows"] = list(names)  # the episode's class
        out["confusion_columns"] = ["no declaration"] + list(names[1:]) + ["premature", "solver failure"]
        return out
    cfg = split.config
    thrown = [[useful_life_left(cfg, pump_seed(r["scenario"]["life_seed"], k), age)
               for k, age in enumerate(r["replacements"])] for r in records]
    return metrics.maintenance_metrics([-r["return"] for r in records],
                                       [r["steps"] * FLIGHT_HOURS for r in records],
                                       [int(r["terminated"]) for r in records], thrown)


def intervals(task: str, records: list[dict], scored: dict) -> dict:
    """The 95 % intervals of a split's numbers (:func:`.metrics.detection_intervals` and its
    two siblings) from the runner's records (Detect's with their scenario records, as a run
    keeps them) and the metrics scored from them."""
    if task == "detect":
        return metrics.detection_intervals(detection_outcomes(records, [r["scenario"] for r in records]))
    if task == "diagnose":
        return metrics.diagnosis_intervals(scored["confusion_matrix"])
    return metrics.maintenance_intervals([-r["return"] for r in records],
                                         [r["steps"] * FLIGHT_HOURS for r in records],
                                         [int(r["terminated"]) for r in records])


def _plain(records: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in ("scenario", "up", "decisions", "scores")}
            | {"scenario_name": r["scenario"].get("name", "")} for r in records]
