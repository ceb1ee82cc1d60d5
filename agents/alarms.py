"""Decision bookkeeping shared by the monitoring baselines: where an episode starts in a
batch of sub-envs, how long each has been going, and how long a verdict has persisted.

Every Detect and Diagnose baseline (:mod:`agents.detectors`, :mod:`agents.features`,
:mod:`agents.classifiers`, :mod:`agents.rl`, :mod:`agents.blind`) acts on a vector env
whose sub-envs restart on their own, so each keeps per-sub-env state that must restart
with the episode. What an agent is told of that depends on the suite: a v2 suite hands it
the env's step info, whose decision time ``t`` marks the first step; from benchmark v3 on
the runner hides the clock and hands it ``episode_start`` alone
(:func:`pump_env.benchmark.runner.agent_view`), so an agent counts its own time.
"""

from __future__ import annotations

import numpy as np

from pump_env.envs.monitor import DECISION_DT


def episode_starts(info: dict) -> np.ndarray:
    """Which sub-envs begin an episode with this decision: ``info["episode_start"]``
    where the info has it (benchmark v3), else those whose decision time ``info["t"]`` [s]
    is the first step's (t <= 0.15 s; a step is 0.1 s)."""
    if "episode_start" in info:
        return np.asarray(info["episode_start"], dtype=bool)
    return np.asarray(info["t"]) <= 0.15


class EpisodeClock:
    """Each sub-env's decision time [s] since its episode began: ``info["t"]`` where the
    info has it, else counted in steps of :data:`~pump_env.envs.monitor.DECISION_DT` from
    each ``episode_start`` (the first decision is at 0.1 s either way). Call
    :meth:`time` once per decision."""

    def __init__(self):
        self._t = None

    def time(self, info: dict) -> np.ndarray:
        if "t" in info:
            return np.asarray(info["t"], dtype=np.float64)
        start = episode_starts(info)
        if self._t is None or self._t.size != start.size:
            self._t = np.zeros(start.size)
        self._t = np.where(start, DECISION_DT, self._t + DECISION_DT)
        return self._t.copy()


class Persistence:
    """Per sub-env, how many windows in a row the same valid verdict has come (restarting
    with each episode, ``starts`` from :func:`episode_starts`)."""

    def __init__(self):
        self._run = None
        self._last = None

    def update(self, verdict: np.ndarray, valid: np.ndarray, starts: np.ndarray) -> np.ndarray:
        if self._run is None or self._run.size != verdict.size:
            self._run = np.zeros(verdict.size, dtype=np.int64)
            self._last = np.full(verdict.size, -1, dtype=np.int64)
        same = valid & (verdict == self._last) & ~np.asarray(starts, dtype=bool)
        self._run = np.where(same, self._run + 1, np.where(valid, 1, 0))
        self._last = verdict
        return self._run
