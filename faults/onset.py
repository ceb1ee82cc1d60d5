"""Stochastic fault onset: seeded processes that generate fault schedules.

* :class:`PoissonEpisodes` — intermittent faults (jamming episodes, sensor faults):
  episodes arrive at ``rate`` per second of fault-free time (an alternating renewal
  process: the next arrival is drawn from the end of the previous episode, so episodes
  never overlap), last a log-normal time with median ``median_duration`` and log-standard
  deviation ``sigma`` (mean median·exp(σ²/2)), with severities uniform in
  [severity_low, severity_high].
* :class:`GammaDegradation` — progressive faults (erosion, wear) over service hours: each
  pump draws its own mean rate (log-normal around ``mean_rate`` with coefficient of
  variation ``rate_cv``); its severity path is a gamma process (independent, gamma-
  distributed, non-negative increments: monotone; van Noortwijk, *A survey of the
  application of gamma processes in maintenance*, Reliab. Eng. Syst. Saf. 94, 2009) with
  ``shape_per_hour`` setting how irregular it is. The path is generated hour by hour from
  the pump's seed, so every query at a given service age, in any order, in any process,
  sees the same level.

Randomness comes only from ``numpy.random.Generator`` objects built from explicit seeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .schedules import Episode, FaultEvent


@dataclass(frozen=True)
class PoissonEpisodes:
    """Intermittent episodes of one fault kind (see module docstring)."""

    kind: str
    rate: float
    median_duration: float
    sigma: float = 1.0
    severity_low: float = 0.125
    severity_high: float = 1.0
    sensor: str | None = None
    magnitude: float = 0.0

    def __post_init__(self) -> None:
        if not self.rate > 0 or not self.median_duration > 0 or self.sigma < 0:
            raise ValueError("rate and median_duration must be > 0 and sigma >= 0")
        if not 0 <= self.severity_low <= self.severity_high:
            raise ValueError("need 0 <= severity_low <= severity_high")

    @property
    def mean_duration(self) -> float:
        return self.median_duration * math.exp(0.5 * self.sigma ** 2)

    def episodes(self, rng: np.random.Generator, horizon: float) -> tuple[Episode, ...]:
        """Episodes starting before ``horizon`` [s]."""
        out, t = [], 0.0
        while True:
            t += rng.exponential(1.0 / self.rate)
            if t >= horizon:
                return tuple(out)
            d = float(self.median_duration * math.exp(self.sigma * rng.standard_normal()))
            s = float(rng.uniform(self.severity_low, self.severity_high))
            out.append(Episode(t, d, s))
            t += d

    def sample(self, rng: np.random.Generator, horizon: float) -> FaultEvent | None:
        """A fault event with the episodes drawn over [0, horizon), or None if there are none."""
        eps = self.episodes(rng, horizon)
        if not eps:
            return None
        return FaultEvent(self.kind, episodes=eps, sensor=self.sensor, magnitude=self.magnitude)


@dataclass(frozen=True)
class GammaDegradation:
    """Progressive degradation of one fault kind over service hours."""

    kind: str
    mean_rate: float  # severity per service hour, averaged over pumps
    rate_cv: float = 0.5
    shape_per_hour: float = 0.05
    edge: str = "all"

    def __post_init__(self) -> None:
        if not (self.mean_rate > 0 and self.shape_per_hour > 0 and self.rate_cv >= 0):
            raise ValueError("mean_rate and shape_per_hour must be > 0, rate_cv >= 0")

    def pump_rate(self, seed: int) -> float:
        """This pump's mean degradation rate [1/h]."""
        rng = np.random.default_rng([seed, 0])
        s2 = math.log1p(self.rate_cv ** 2)
        return float(self.mean_rate * math.exp(math.sqrt(s2) * rng.standard_normal() - 0.5 * s2))

    def level(self, seed: int, hours) -> np.ndarray:
        """Severity of pump ``seed`` at service ages ``hours`` [h] (monotone in age)."""
        hours = np.asarray(hours, dtype=np.float64)
        if np.any(hours < 0):
            raise ValueError("service age must be >= 0 h")
        n = int(math.ceil(float(np.max(hours, initial=0.0)))) + 1
        scale = self.pump_rate(seed) / self.shape_per_hour
        rng = np.random.default_rng([seed, 1])
        steps = rng.gamma(self.shape_per_hour, scale, size=n)
        path = np.concatenate([[0.0], np.cumsum(steps)])
        return np.interp(hours, np.arange(n + 1, dtype=np.float64), path)

    def event(self, seed: int, age_hours: float, duration_s: float) -> FaultEvent:
        """The fault over one run of ``duration_s`` seconds starting at service age
        ``age_hours``: the severity grows from its level at the start to its level at the
        end of the run."""
        s0, s1 = self.level(seed, [age_hours, age_hours + duration_s / 3600.0])
        return FaultEvent(self.kind, onset=0.0, severity=float(s1), initial=float(s0),
                          ramp=float(duration_s), edge=self.edge)
