"""Blind baselines: policies that never look at the observation, as leaderboard rows, so
that nobody mistakes a loophole of a metric for skill.

* :class:`AlarmAt` (Detect): raises the alarm once, at a fixed time, and holds it;
* :class:`DeclareAtOnce` (Diagnose): declares the most common fault class at the first
  decision;
* :class:`DeclareAtEnd` (Diagnose): declares it at a fixed late time (the last decision of
  a 60 s episode by default).

The most common class is the one with the largest total sampling weight in the default
sampler (:class:`pump_env.sampler.SamplerConfig`; ties go to the lowest class: jamming).
"""

from __future__ import annotations

import numpy as np

from faults import CLASS_OF
from pump_env.sampler import SamplerConfig

from ._args import number_arg, require_task
from .alarms import EpisodeClock


def most_common_class() -> int:
    """The fault class with the largest total weight in the default sampler."""
    weights: dict[int, float] = {}
    for kind, w in SamplerConfig().fault_weights.items():
        label = CLASS_OF[kind]
        weights[label] = weights.get(label, 0.0) + w
    return max(sorted(weights), key=lambda k: weights[k])


class AlarmAt:
    """Detect: alarm up from ``alarm-at=T`` seconds on (default 30 s), whatever it sees."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, arg: str | None = None):
        require_task(env_id, "detect", "alarm-at")
        self.at = number_arg(30.0 if arg is None else arg, "alarm-at", "s")
        self.clock = EpisodeClock()

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        return (self.clock.time(info) >= self.at - 1e-9).astype(np.int64)


class DeclareAtEnd:
    """Diagnose: declares the most common fault class at ``declare-at-end=T`` seconds
    (default 59.9 s, the last decision of a 60 s episode)."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    default = 59.9

    def __init__(self, env_id: str, arg: str | None = None):
        require_task(env_id, "diagnose", type(self).__name__)
        self.at = number_arg(self.default if arg is None else arg, "declare time", "s")
        self.cls = most_common_class()
        self.clock = EpisodeClock()

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        return np.where(self.clock.time(info) >= self.at - 1e-9, self.cls, 0).astype(np.int64)


class DeclareAtOnce(DeclareAtEnd):
    """Diagnose: declares the most common fault class at the first decision."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    default = 0.0
