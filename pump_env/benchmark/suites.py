"""Frozen benchmark suites: each split is a sampler config, the sensor channels and a seed range.

A suite's identity is the hash of its whole definition (:meth:`Suite.version_hash`),
printed with every result beside the model and metrics versions (:mod:`pump_env.versions`).
The monitoring suites (docs/benchmark.md):

* ``train`` / ``val``: the ``basic``, ``paper`` and ``flight`` load families (all with the
  governor's speed band, low openings and transient-rich missions), severities 0.3 .. 0.7;
* ``test``: the held-out load *profile*, the ``utility`` mission, on the same envelope and
  severities, so it measures generalisation to an unseen profile, not to another world;
* ``test-severity``: the training families at held-out severities 0.7 .. 1 (reported
  apart from ``test``, so each hold-out has its own number);
* ``healthy-hours`` (Detect only): 40 healthy one-hour utility missions, 40 flight hours,
  on which a false-alarm rate of 0.1 per flight hour is 4 alarms and can be resolved;
* ``quick``: 16 ten-second training episodes, for the demo and CI.

Every episode draws its oil temperature (flights warm up from a cold soak to 40 .. 100
degC; the training families' steady loads hold the oil anywhere in -10 .. 100 degC,
:data:`STEADY_TEMPERATURES`, so that a model has seen the cold oil a mission starts in)
and the monitoring suites read the oil temperature probe as a fifth channel, so a model
can learn how temperature moves the case drain.

``diagnose-pistons-v3`` draws benchmark v3's envelope at ripple fidelity: the
piston-resolved signals, half the worn pumps worn on one piston alone, and Diagnose's
one-piston class (:func:`_piston_splits`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

from ..envs import env_id
from ..envs.tasks import MAX_DELAY
from ..envs.maintain import MaintainConfig
from ..sampler import SamplerConfig
from ..sensors import DEFAULT_CHANNELS, MONITOR_CHANNELS

#: Fresh draws (:meth:`Split.fresh`): nonce K owns the seeds FRESH_BASE + K x FRESH_BLOCK
#: onwards, far above every fixed split's (all below 10^6), and a sampler seed stays below
#: 2^63 for every nonce.
FRESH_BASE, FRESH_BLOCK, FRESH_NONCES = 10**9, 10**6, 10**9


@dataclass(frozen=True)
class Split:
    """A split: the episode distribution and the seeds [first, first + count), at a model
    ``fidelity`` (``"mean"``; ``"ripple"``: the piston-resolved signals of ripple
    fidelity, :mod:`dynamics.ripple`, with the one-piston class)."""

    config: SamplerConfig | MaintainConfig
    first_seed: int
    count: int
    channels: tuple[str, ...] = DEFAULT_CHANNELS
    fidelity: str = "mean"

    @property
    def seeds(self) -> range:
        return range(self.first_seed, self.first_seed + self.count)

    def fresh(self, count: int, nonce: int) -> "Split":
        """A fresh sample of this split's distribution: ``count`` seeds of the block that
        ``nonce`` names (:data:`FRESH_BASE` + nonce x :data:`FRESH_BLOCK` on), disjoint from
        every fixed split's seeds and from every other nonce's; the same nonce, the same
        episodes. ``ValueError`` naming the field for a count or nonce out of range."""
        if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= FRESH_BLOCK:
            raise ValueError(f"fresh = {count!r}: give a whole number of episodes, 1 .. {FRESH_BLOCK}")
        if isinstance(nonce, bool) or not isinstance(nonce, int) or not 0 <= nonce < FRESH_NONCES:
            raise ValueError(f"nonce = {nonce!r}: give a whole number 0 .. {FRESH_NONCES - 1}")
        return dataclasses.replace(self, first_seed=FRESH_BASE + nonce * FRESH_BLOCK, count=count)

    def env_kwargs(self) -> dict:
        key = "config" if isinstance(self.config, MaintainConfig) else "sampler"
        kwargs = {key: self.config, "channels": self.channels}
        if self.fidelity != "mean":
            kwargs["fidelity"] = self.fidelity
        return kwargs


def _record(config: SamplerConfig | MaintainConfig) -> dict:
    """The definition of a split's config that its suite's hash covers."""
    return config.asdict() if isinstance(config, SamplerConfig) else dataclasses.asdict(config)


@dataclass(frozen=True)
class Suite:
    """A frozen suite: its env id, its splits by name, and what an agent is told besides
    the observation (``hidden_clock`` False: the env's whole step info, as the v2 suites
    gave it; True, from v3 on: only which sub-envs began an episode,
    :func:`pump_env.benchmark.runner.agent_view`). ``shifts``: the named shift splits and
    what each holds out (scored each on its own)."""

    name: str
    env_id: str
    splits: dict
    hidden_clock: bool = False
    shifts: dict = dataclasses.field(default_factory=dict)

    def version_hash(self) -> str:
        definition = {"name": self.name, "env_id": self.env_id,
                      "splits": {k: {"config": _record(s.config), "first_seed": s.first_seed,
                                     "count": s.count, "channels": list(s.channels),
                                     # splits at mean-value fidelity predate the field: their record leaves it out
                                     **({"fidelity": s.fidelity} if s.fidelity != "mean" else {})}
                                 for k, s in sorted(self.splits.items())}}
        if self.hidden_clock:  # v2 suites predate the field: their hash leaves it out
            definition["hidden_clock"] = True
        return hashlib.sha256(json.dumps(definition, sort_keys=True).encode()).hexdigest()[:12]

    def split(self, name: str) -> Split:
        if name not in self.splits:
            raise ValueError(f"suite {self.name!r} has no split {name!r}; splits: {', '.join(self.splits)}")
        return self.splits[name]


#: The oil temperatures [°C] of the training families' steady episodes (``basic``,
#: ``paper``): down to the coldest cold soak a mission starts from, so that the healthy
#: map and the classifiers have seen cold oil (at the sampler's default 40 .. 100 °C, a
#: features model saw 3 episodes below 10 °C in 600 and raised half its false alarms
#: over the healthy hours on the missions that start cold; docs/benchmark.md).
STEADY_TEMPERATURES = (-10.0, 100.0)


def _monitor_splits(detect: bool) -> dict:
    train = dict(families=("basic", "paper", "flight"), severity_range=(0.3, 0.7),
                 steady_temperature_range=STEADY_TEMPERATURES)
    ch = MONITOR_CHANNELS
    splits = {
        "train": Split(SamplerConfig(**train), 0, 2000, ch),
        "val": Split(SamplerConfig(**train), 100_000, 200, ch),
        "test": Split(SamplerConfig(families=("utility",), severity_range=(0.3, 0.7)), 200_000, 500, ch),
        "test-severity": Split(SamplerConfig(**{**train, "severity_range": (0.7, 1.0)}), 250_000, 300, ch),
        "quick": Split(SamplerConfig(duration=10.0, **train), 300_000, 16, ch),
    }
    if detect:
        splits["healthy-hours"] = Split(SamplerConfig(duration=3600.0, families=("utility",), p_healthy=1.0),
                                        400_000, 40, ch)
    return splits


def onsets_anywhere(duration: float) -> float:
    """Benchmark v3's ``onset_fraction`` for flights of ``duration`` [s]: onsets anywhere
    but in the last :data:`~pump_env.envs.tasks.MAX_DELAY`, so that every event's detection
    window closes inside the flight and healthy and faulty time come from the same flights
    (v2: the first 30 %)."""
    return 1.0 - MAX_DELAY / duration


#: Benchmark v3's training envelope (``train`` and ``val``): the ``basic``, ``paper`` and
#: ``flight`` families (every one in the governor's speed band), severities 0.3 .. 1, onsets
#: anywhere, oil from the coldest soak a helicopter starts in (-40 °C) to the hot end (120
#: °C, where a healthy pump at the rated load is near its stroke stop), and one faulty
#: flight in ten with a second fault during the first.
ENVELOPE = dict(families=("basic", "paper", "flight"), severity_range=(0.3, 1.0),
                onset_fraction=onsets_anywhere(60.0), steady_temperature_range=(-40.0, 120.0),
                cold_soak_range=(-40.0, 40.0), temperature_range=(40.0, 120.0), second_fault_share=0.1)

#: Benchmark v3's named shift splits: (what differs from :data:`ENVELOPE`, why it is held out).
SHIFTS = {
    "unseen-load": (dict(families=("utility",)),
                    "the utility mission, a load profile no training family has (its phases lie "
                    "inside the flight envelope): generalisation to an unseen profile"),
    "cold-start": (dict(families=("flight",), cold_soak_range=(-40.0, -10.0), flight_time_range=(0.0, 300.0)),
                   "a winter start: oil soaked at -40 .. -10 °C, the first 5 minutes after engine "
                   "start, where the healthy case pressure and drain read far from their warm values"),
    "hot-oil": (dict(steady_temperature_range=(105.0, 120.0), temperature_range=(105.0, 120.0),
                     flight_time_range=(1800.0, 2400.0)),
                "oil at 105 .. 120 °C, where a healthy pump nears its stroke stop as full slipper "
                "wear does at 60 °C (docs/benchmark.md, look-alikes)"),
    "incipient": (dict(severity_range=(0.15, 0.3)),
                  "severities 0.15 .. 0.3, below the training range: faults caught early"),
    "overlapping": (dict(second_fault_share=1.0),
                    "every faulty flight has a second fault, of another class, beginning while the "
                    "first is active"),
    "short-jams": (dict(fault_weights={"jamming": 1.0}, jam_median_duration=0.05),
                   "jams only, with a median duration of 50 ms (three in four shorter than 0.1 s, "
                   "one decision step)"),
}


def _v3_splits(detect: bool) -> dict:
    """Benchmark v3's monitoring splits: ``train``, ``val`` and ``test`` on
    :data:`ENVELOPE`, each of :data:`SHIFTS`, and ``quick``. Detect's ``test`` holds 3300
    flights, about 38 healthy flight hours, so that a false-alarm rate of 0.1 per flight
    hour is resolved where detection is scored (the 95 % Poisson upper bound of zero
    alarms, 3.69, is under 0.1 per hour from 37 h), and each Detect shift split 400
    flights (4.4 .. 5.8 healthy hours: zero alarms bound the rate below 1 per flight hour);
    Diagnose's test 500, its shift splits 300."""
    ch = MONITOR_CHANNELS
    test, shift, val = (3300, 400, 1000) if detect else (500, 300, 300)
    splits = {
        "train": Split(SamplerConfig(**ENVELOPE), 0, 2000, ch),
        "val": Split(SamplerConfig(**ENVELOPE), 100_000, val, ch),
        "test": Split(SamplerConfig(**ENVELOPE), 200_000, test, ch),
        "quick": Split(SamplerConfig(**{**ENVELOPE, "duration": 10.0, "onset_fraction": onsets_anywhere(10.0)}),
                       300_000, 16, ch),
    }
    for k, (name, (change, _)) in enumerate(SHIFTS.items()):
        splits[name] = Split(SamplerConfig(**{**ENVELOPE, **change}), 500_000 + 20_000 * k, shift, ch)
    return splits


def _piston_splits() -> dict:
    """Benchmark v3's piston-resolved Diagnose splits: :data:`ENVELOPE` at ripple fidelity
    (:mod:`dynamics.ripple`), where half the worn pumps wear one piston alone and Diagnose
    has the one-piston class (:data:`faults.PISTON_CLASS_NAMES`); seeds of their own."""
    ch = MONITOR_CHANNELS
    return {
        "train": Split(SamplerConfig(**ENVELOPE), 1_000_000 - 5000, 2000, ch, "ripple"),
        "val": Split(SamplerConfig(**ENVELOPE), 1_000_000 - 3000, 300, ch, "ripple"),
        "test": Split(SamplerConfig(**ENVELOPE), 1_000_000 - 2500, 500, ch, "ripple"),
        "quick": Split(SamplerConfig(**{**ENVELOPE, "duration": 10.0, "onset_fraction": onsets_anywhere(10.0)}),
                       1_000_000 - 1000, 16, ch, "ripple"),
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
    Suite("detect-v2", "PumpHealth/Detect-v2", _monitor_splits(detect=True)),
    Suite("diagnose-v2", "PumpHealth/Diagnose-v2", _monitor_splits(detect=False)),
    Suite("maintain-v2", env_id("maintain"), _maintain_splits()),
    Suite("detect-v3", "PumpHealth/Detect-v3", _v3_splits(detect=True), hidden_clock=True,
          shifts={k: why for k, (_, why) in SHIFTS.items()}),
    Suite("diagnose-v3", env_id("diagnose"), _v3_splits(detect=False), hidden_clock=True,
          shifts={k: why for k, (_, why) in SHIFTS.items()}),
    Suite("diagnose-pistons-v3", env_id("diagnose"), _piston_splits(), hidden_clock=True),
)}


#: Retired suites, why, and what replaced them.
RETIRED = {
    **{f"{t}-v0": ("the second physics revision", f"{t}-v2") for t in ("detect", "diagnose", "maintain")},
    **{f"{t}-v1": ("benchmark v2 (fair splits, per-event and time-aware metrics)", f"{t}-v2")
       for t in ("detect", "diagnose", "maintain")},
}


def suite(name: str) -> Suite:
    """The suite called ``name``; a clear error for an unknown or retired name."""
    if name in RETIRED:
        why, now = RETIRED[name]
        raise ValueError(f"suite {name!r} was retired with {why} (its results are not comparable "
                         f"with today's); use {now!r}")
    if name not in SUITES:
        raise ValueError(f"unknown suite {name!r}; suites: {', '.join(SUITES)}")
    return SUITES[name]
