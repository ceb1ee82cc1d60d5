"""Decision bookkeeping shared by the monitoring baselines: where an episode starts in a
batch of sub-envs, and how long a verdict has persisted.

Every Detect and Diagnose baseline (:mod:`agents.detectors`, :mod:`agents.features`,
:mod:`agents.classifiers`, :mod:`agents.rl`) acts on a vector env whose sub-envs restart
on their own, so each keeps per-sub-env state that must restart with the episode.
"""

from __future__ import annotations

import numpy as np


def episode_starts(t) -> np.ndarray:
    """Which sub-envs begin an episode with this decision: their decision time ``t`` [s]
    (``info["t"]``) is the first step's (t <= 0.15 s; a step is 0.1 s)."""
    return np.asarray(t) <= 0.15


class Persistence:
    """Per sub-env, how many windows in a row the same valid verdict has come (restarting
    with each episode, recognised by its first decision time t <= 0.15 s)."""

    def __init__(self):
        self._run = None
        self._last = None

    def update(self, verdict: np.ndarray, valid: np.ndarray, t) -> np.ndarray:
        if self._run is None or self._run.size != verdict.size:
            self._run = np.zeros(verdict.size, dtype=np.int64)
            self._last = np.full(verdict.size, -1, dtype=np.int64)
        same = valid & (verdict == self._last) & ~episode_starts(t)
        self._run = np.where(same, self._run + 1, np.where(valid, 1, 0))
        self._last = verdict
        return self._run
