"""Maintenance policies for Maintain-v2: run to failure, fixed interval, condition based,
predictive.

The observation is the flight's built-in test at 100 Hz (rows 0..99; the valve is open
and the pump steady on rows 30..49) and an inspection row.
"""

from __future__ import annotations

import numpy as np

from ._args import number_arg, require_task
from .detectors import NeverAlarm

Q_CASE = 2
STEADY = slice(30, 50)


class RunToFailure(NeverAlarm):
    """Never inspects or replaces: action 0 every flight, as :class:`NeverAlarm`."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"


class FixedInterval:
    """Replaces the pump every ``interval_h`` flight hours of its age."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, interval_h: float = 500.0):
        require_task(env_id, "maintain", "fixed-interval")
        self.interval_h = number_arg(interval_h, "fixed-interval", "flight hours", above=True)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        age_h = np.asarray(info["t"]) / 3600.0
        return np.where(age_h >= self.interval_h, 2, 0).astype(np.int64)


class ConditionBased:
    """Replaces when the BIT's steady case drain exceeds ``drain_limit`` x nominal."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, drain_limit: float = 2.0):
        require_task(env_id, "maintain", "condition-based")
        self.drain_limit = number_arg(drain_limit, "condition-based drain limit", "x nominal", above=True)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        drain = obs[:, STEADY, Q_CASE].mean(axis=1)
        return np.where(drain > self.drain_limit, 2, 0).astype(np.int64)


class Predictive:
    """Replaces when the remaining useful life predicted from the BIT trend runs short.

    Per sub-env it keeps the steady case-drain reading of every BIT of the fitted pump
    (the history restarts when the age drops: a new pump or a new life), fits a straight
    line over the last ``window`` flights, and predicts the age at which the drain will
    reach ``drain_failure`` x nominal (the BIT's failure limit, 1.5 L/min = 2.38 x
    0.63 L/min); it replaces when that is less than ``lead_h`` flight hours away, or at
    once above ``drain_failure`` - ``margin``. Wear only grows, so the trend is the
    prognosis; a young pump with too few points is left alone.
    """

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, drain_failure: float = 1.5 / 0.63, margin: float = 0.1,
                 lead_h: float = 30.0, window: int = 40, min_points: int = 10):
        require_task(env_id, "maintain", "predictive")
        drain_failure = number_arg(drain_failure, "predictive drain failure limit", "x nominal", above=True)
        self.drain_failure, self.margin, self.lead_h = drain_failure, margin, lead_h
        self.window, self.min_points = window, min_points
        self._ages: list[list[float]] = []
        self._drains: list[list[float]] = []

    def predicted_failure_age(self, i: int) -> float:
        """The age [h] at which sub-env ``i``'s drain trend reaches the limit (inf if flat)."""
        ages = np.array(self._ages[i][-self.window:])
        drains = np.array(self._drains[i][-self.window:])
        if ages.size < self.min_points or np.ptp(ages) <= 0:
            return np.inf
        slope, intercept = np.polyfit(ages, drains, 1)
        return (self.drain_failure - intercept) / slope if slope > 0 else np.inf

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        n = obs.shape[0]
        if len(self._ages) != n:
            self._ages, self._drains = [[] for _ in range(n)], [[] for _ in range(n)]
        age_h = np.asarray(info["t"]) / 3600.0
        drain = obs[:, STEADY, Q_CASE].mean(axis=1)
        out = np.zeros(n, dtype=np.int64)
        for i in range(n):
            if self._ages[i] and age_h[i] < self._ages[i][-1]:
                self._ages[i], self._drains[i] = [], []
            self._ages[i].append(float(age_h[i]))
            self._drains[i].append(float(drain[i]))
            soon = self.predicted_failure_age(i) - age_h[i] < self.lead_h
            if soon or drain[i] > self.drain_failure - self.margin:
                out[i] = 2
                self._ages[i], self._drains[i] = [], []
        return out
