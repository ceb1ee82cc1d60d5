"""Frozen benchmark suites: each split is a sampler config plus a seed range.

A suite's identity is the hash of its whole definition (:meth:`Suite.version_hash`),
printed with every result. ``test`` holds out a load-cycle family (``flight``) and a band
of severities (0.7 .. 1 against 0.3 .. 0.7 in ``train``), so a score measures
generalisation, not memory. ``quick`` is a small split for the demo and CI.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

from ..envs.maintain import MaintainConfig
from ..sampler import SamplerConfig


@dataclass(frozen=True)
class Split:
    """A split: the episode distribution and the seeds [first, first + count)."""

    config: SamplerConfig | MaintainConfig
    first_seed: int
    count: int

    @property
    def seeds(self) -> range:
        return range(self.first_seed, self.first_seed + self.count)

    def env_kwargs(self) -> dict:
        key = "config" if isinstance(self.config, MaintainConfig) else "sampler"
        return {key: self.config}


@dataclass(frozen=True)
class Suite:
    name: str
    env_id: str
    splits: dict

    def version_hash(self) -> str:
        definition = {"name": self.name, "env_id": self.env_id,
                      "splits": {k: {"config": dataclasses.asdict(s.config), "first_seed": s.first_seed,
                                     "count": s.count} for k, s in sorted(self.splits.items())}}
        return hashlib.sha256(json.dumps(definition, sort_keys=True).encode()).hexdigest()[:12]

    def split(self, name: str) -> Split:
        if name not in self.splits:
            raise ValueError(f"suite {self.name!r} has no split {name!r}; splits: {', '.join(self.splits)}")
        return self.splits[name]


def _monitor_splits() -> dict:
    train = dict(families=("basic", "paper"), severity_range=(0.3, 0.7))
    return {
        "train": Split(SamplerConfig(**train), 0, 2000),
        "val": Split(SamplerConfig(**train), 100_000, 200),
        "test": Split(SamplerConfig(families=("flight",), severity_range=(0.7, 1.0)), 200_000, 500),
        "quick": Split(SamplerConfig(duration=10.0, **train), 300_000, 16),
    }


def _maintain_splits() -> dict:
    fast = dict(max_flights=60, wear_rates={"slipper-wear": 0.01, "piston-wear": 0.007, "erosion": 0.01})
    return {
        "train": Split(MaintainConfig(), 0, 200),
        "val": Split(MaintainConfig(), 100_000, 40),
        "test": Split(MaintainConfig(rate_cv=0.6), 200_000, 100),
        "quick": Split(MaintainConfig(**fast), 300_000, 8),
    }


SUITES = {s.name: s for s in (
    Suite("detect-v1", "PumpHealth/Detect-v1", _monitor_splits()),
    Suite("diagnose-v1", "PumpHealth/Diagnose-v1", _monitor_splits()),
    Suite("maintain-v1", "PumpHealth/Maintain-v1", _maintain_splits()),
)}


#: Suites retired with the second physics revision (their observations came from the old
#: model), and what replaced them.
RETIRED = {"detect-v0": "detect-v1", "diagnose-v0": "diagnose-v1", "maintain-v0": "maintain-v1"}


def suite(name: str) -> Suite:
    """The suite called ``name``; a clear error for an unknown or retired name."""
    if name in RETIRED:
        raise ValueError(f"suite {name!r} was retired with the second physics revision (its results "
                         f"are not comparable with today's model); use {RETIRED[name]!r}")
    if name not in SUITES:
        raise ValueError(f"unknown suite {name!r}; suites: {', '.join(SUITES)}")
    return SUITES[name]
