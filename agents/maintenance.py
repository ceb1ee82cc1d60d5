"""Maintenance policies for Maintain-v1: run to failure, fixed interval, condition based.

The observation is the flight's built-in test at 100 Hz (rows 0..99; the valve is open
and the pump steady on rows 30..49) and an inspection row.
"""

from __future__ import annotations

import numpy as np

from .detectors import NeverAlarm

Q_CASE = 2
STEADY = slice(30, 50)


class RunToFailure(NeverAlarm):
    """Never inspects or replaces: action 0 every flight, as :class:`NeverAlarm`."""


class FixedInterval:
    """Replaces the pump every ``interval_h`` flight hours of its age."""

    def __init__(self, env_id: str, interval_h: float = 500.0):
        self.interval_h = interval_h

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        age_h = np.asarray(info["t"]) / 3600.0
        return np.where(age_h >= self.interval_h, 2, 0).astype(np.int64)


class ConditionBased:
    """Replaces when the BIT's steady case drain exceeds ``drain_limit`` x nominal."""

    def __init__(self, env_id: str, drain_limit: float = 2.0):
        self.drain_limit = drain_limit

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        drain = obs[:, STEADY, Q_CASE].mean(axis=1)
        return np.where(drain > self.drain_limit, 2, 0).astype(np.int64)
