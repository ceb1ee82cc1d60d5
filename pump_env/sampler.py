"""Scenario samplers: documented distributions over scenarios, drawn from a seed.

:class:`SamplerConfig` is the distribution (serialisable: ``dataclasses.asdict``); its
:meth:`~SamplerConfig.sample` draws one validated :class:`~pump_env.scenarios.Scenario`
from an integer seed — same seed, same scenario, in any process. A draw picks a load cycle
from the allowed families, then with probability ``p_healthy`` no fault, else one fault
kind (weights ``fault_weights``):

* ``jamming``: Poisson episodes (rate ``jam_rate`` [1/s], log-normal durations with median
  ``jam_median_duration`` [s]; at least one episode is forced inside the episode). Each
  episode is a contaminant with one of three make-ups, drawn with weights ``jam_mix``:
  pure ``stiction`` (breakaway friction only), pure ``obstruction`` (a share of the supply
  edge blocked only) or ``both``; each component present has its own severity uniform in
  ``severity_range`` (friction: that share of 40 N; obstruction: that share of the edge),
  drawn independently of the other (:mod:`faults.schedules`). Each episode, with probability
  ``jam_transient_share``, is moved to start 0.05 .. 0.3 s before a load transient of the
  episode (:func:`pump_env.loads.transients`; one not taken by another jam episode,
  picked at random) and lasts past it, since a jam shows when the load moves while the
  spool cannot (an episode without a free transient stays where it was drawn);
* progressive kinds (``erosion``, ``slipper-wear``, ``piston-wear``, ``cradle-friction``):
  a severity uniform in ``severity_range``, present from an onset uniform in the first
  ``onset_fraction`` of the episode (0 onset = already worn when the flight starts);
  cradle friction has weight 0 by default: the default sensors cannot see it
  (docs/benchmark.md), so a benchmark that drew it would score luck;
* sensor faults: one of bias, drift, stuck, dropout on one channel, onset uniform;
* a second fault (overlapping faults): with probability ``second_fault_share`` a faulty
  draw has one more fault, of a kind of another class than the first's (weights
  ``fault_weights``), beginning while the first is active and within the first
  ``onset_fraction`` of the episode (at a time uniform over that part of a jam episode
  picked at random among those begun by then, or of a progressive or sensor fault from
  its onset; none if every jam episode begins later); a second jam is one episode of the
  usual make-up and duration. It draws from a stream of
  its own, so a config with the share 0 draws exactly what it drew before the option.

Every draw also has an oil temperature (its own random stream, so the load and fault of a
seed do not depend on it): for the steady families (``basic``, ``paper``) a constant
uniform in ``steady_temperature_range`` [°C]; for the missions (``flight``, ``utility``) a
warm-up from cold soak, the oil starting at a temperature uniform in ``cold_soak_range``
and approaching an operating temperature uniform in ``temperature_range`` [°C]
exponentially, with a time constant uniform in
``warmup_time_range`` [s], the episode starting a time uniform in ``flight_time_range`` [s]
after engine start (so an episode sees any part of the warm-up).
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import math
from dataclasses import dataclass, field

import numpy as np

from faults import CLASS_OF, PoissonEpisodes

from . import loads
from .scenarios import Scenario, from_dict
from .sensors import CHANNELS, DEFAULT_CHANNELS

_SENSOR_KINDS = ("sensor-bias", "sensor-drift", "sensor-stuck", "sensor-dropout")
#: Fields added to :class:`SamplerConfig` after suites were frozen, with the default at
#: which each draws what the config drew before it (:meth:`SamplerConfig.asdict`).
ADDED_FIELDS = {"second_fault_share": 0.0}
#: The make-ups a jam episode may have (``SamplerConfig.jam_mix``).
JAM_MAKEUPS = ("stiction", "obstruction", "both")


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


@dataclass(frozen=True)
class SamplerConfig:
    """A distribution over scenarios (see the module docstring for each field's role)."""

    duration: float = 60.0
    output_rate: float = 1000.0
    families: tuple[str, ...] = ("basic", "paper", "flight")
    p_healthy: float = 0.4
    fault_weights: dict = field(default_factory=lambda: {
        "jamming": 1.0, "erosion": 1.0, "slipper-wear": 0.5, "piston-wear": 0.5,
        "cradle-friction": 0.0, "sensor": 1.0})
    severity_range: tuple[float, float] = (0.3, 1.0)
    onset_fraction: float = 0.3
    jam_rate: float = 0.2
    jam_median_duration: float = 1.0
    jam_transient_share: float = 0.5
    jam_mix: dict = field(default_factory=lambda: {"stiction": 1.0, "obstruction": 1.0, "both": 1.0})
    sensor_channels: tuple[str, ...] = DEFAULT_CHANNELS
    temperature_range: tuple[float, float] = (40.0, 100.0)
    steady_temperature_range: tuple[float, float] = (40.0, 100.0)
    cold_soak_range: tuple[float, float] = (-10.0, 40.0)
    warmup_time_range: tuple[float, float] = (300.0, 900.0)
    flight_time_range: tuple[float, float] = (0.0, 2400.0)
    second_fault_share: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # types first, so the range checks below can compare
            v = getattr(self, f.name)
            if f.name.endswith("_range"):
                if not (isinstance(v, (tuple, list)) and len(v) == 2 and all(map(_is_number, v))):
                    raise ValueError(f"{f.name} = {v!r}: give (low, high), two numbers")
            elif f.type == "float" and not _is_number(v):
                raise ValueError(f"{f.name} = {v!r}: must be a number")
        if not (math.isfinite(self.output_rate) and 1.0 <= self.output_rate <= 1e6):
            raise ValueError(f"output_rate = {self.output_rate} Hz: allowed 1 .. 1e6 Hz")
        if not (math.isfinite(self.jam_rate) and 0.0 <= self.jam_rate <= 100.0):
            raise ValueError(f"jam_rate = {self.jam_rate} per s: allowed 0 .. 100 per s")
        if not (math.isfinite(self.jam_median_duration) and 0.0 < self.jam_median_duration <= 3600.0):
            raise ValueError(f"jam_median_duration = {self.jam_median_duration} s: allowed (0, 3600] s")
        bad = [f for f in self.families if f not in loads.FAMILIES]
        if bad or not self.families:
            raise ValueError(f"families {list(self.families)}: give one or more of {', '.join(loads.FAMILIES)}")
        if not 0.0 <= self.p_healthy <= 1.0:
            raise ValueError(f"p_healthy = {self.p_healthy}: allowed 0 .. 1")
        lo, hi = self.severity_range
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(f"severity_range = {self.severity_range}: need 0 <= low <= high <= 1")
        if not 0.0 <= self.second_fault_share <= 1.0:
            raise ValueError(f"second_fault_share = {self.second_fault_share}: allowed 0 .. 1")
        if not 0.0 <= self.jam_transient_share <= 1.0:
            raise ValueError(f"jam_transient_share = {self.jam_transient_share}: allowed 0 .. 1")
        if not 0.0 < self.onset_fraction <= 1.0:
            raise ValueError(f"onset_fraction = {self.onset_fraction}: allowed (0, 1]")
        if not 1.0 <= self.duration <= 3600.0:
            raise ValueError(f"duration = {self.duration} s: allowed 1 .. 3600 s")
        for name in ("temperature_range", "steady_temperature_range", "cold_soak_range"):
            lo, hi = getattr(self, name)
            if not -40.0 <= lo <= hi <= 135.0:
                raise ValueError(f"{name} = {(lo, hi)} degC: need -40 <= low <= high <= 135")
        for name in ("warmup_time_range", "flight_time_range"):
            lo, hi = getattr(self, name)
            if not 0.0 <= lo <= hi <= 36000.0 or (name == "warmup_time_range" and lo <= 0.0):
                raise ValueError(f"{name} = {(lo, hi)} s: need 0 < low <= high <= 36000")
        unknown = set(self.fault_weights) - {"jamming", "erosion", "slipper-wear", "piston-wear",
                                             "cradle-friction", "sensor"}
        if unknown or not any(w > 0 for w in self.fault_weights.values()):
            raise ValueError(f"fault_weights: unknown kinds {sorted(unknown)} or no positive weight")
        if not all(math.isfinite(w) and w >= 0 for w in self.fault_weights.values()):
            raise ValueError(f"fault_weights {self.fault_weights}: each weight must be finite and >= 0")
        if (set(self.jam_mix) - set(JAM_MAKEUPS) or not any(w > 0 for w in self.jam_mix.values())
                or not all(_is_number(w) and math.isfinite(w) and w >= 0 for w in self.jam_mix.values())):
            raise ValueError(f"jam_mix {self.jam_mix}: weights >= 0 for {', '.join(JAM_MAKEUPS)}, one positive")
        odd = [c for c in self.sensor_channels if c not in CHANNELS]
        if odd or not self.sensor_channels:
            raise ValueError(f"sensor_channels {list(self.sensor_channels)}: give one or more of "
                             f"{', '.join(CHANNELS)}")

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        SAMPLER_CLASSES[cls.class_name()] = cls

    @classmethod
    def class_name(cls) -> str:
        """The name a file records for this sampler class: its module and class name."""
        return f"{cls.__module__}.{cls.__qualname__}"

    @staticmethod
    def from_record(class_name: str, fields: dict) -> "SamplerConfig":
        """The sampler a file recorded: class ``class_name`` (:meth:`class_name`) with its
        ``fields`` (JSON lists as tuples). Only :class:`SamplerConfig` and its subclasses
        are built, looked up by name (a subclass's module is imported if it lies in this
        package or in ``agents``, so a file cannot name code to run); any other name is a
        ``ValueError`` naming it."""
        module = class_name.rpartition(".")[0]
        if class_name not in SAMPLER_CLASSES and module.split(".")[0] in ("pump_env", "agents"):
            with contextlib.suppress(ImportError):
                importlib.import_module(module)
        if class_name not in SAMPLER_CLASSES:
            raise ValueError(f"sampler class {class_name!r} is not a known sampler (SamplerConfig or a "
                             "subclass defined in pump_env or agents)")
        return SAMPLER_CLASSES[class_name](**{k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()})

    def asdict(self) -> dict:
        """The fields as a plain dict, leaving out a field of :data:`ADDED_FIELDS` that holds
        its default, so that a config's record (a suite's hash, a dataset's attribute)
        stays what it was before that field existed."""
        return {k: v for k, v in dataclasses.asdict(self).items()
                if not (k in ADDED_FIELDS and v == ADDED_FIELDS[k])}

    def _makeup(self, rng: np.random.Generator) -> tuple[float, float]:
        """(friction severity, obstruction share) of one jam episode: a make-up drawn by
        ``jam_mix``, then each component it has uniform in ``severity_range``."""
        names = [k for k in JAM_MAKEUPS if self.jam_mix.get(k, 0.0) > 0]
        w = np.array([self.jam_mix[k] for k in names], dtype=float)
        makeup = names[rng.choice(len(names), p=w / w.sum())]
        lo, hi = self.severity_range
        friction, obstruction = (float(v) for v in rng.uniform(lo, hi, size=2))
        return (0.0 if makeup == "obstruction" else friction, 0.0 if makeup == "stiction" else obstruction)

    def _jams(self, rng: np.random.Generator, transients: np.ndarray) -> list[tuple[float, float, float]]:
        """(start, duration, severity) of each jam episode (see the module docstring). The
        severity is the process's draw, which the caller leaves unused (each episode's
        components come from :meth:`_makeup`); it is still drawn, so that a seed draws the
        same episode times as it did before jams had two components."""
        lo, hi = self.severity_range
        proc = PoissonEpisodes("jamming", self.jam_rate, self.jam_median_duration, 1.0, lo, hi)
        eps = [(e.start, e.duration, e.severity) for e in proc.episodes(rng, self.duration)]
        if not eps:  # a faulty draw has at least one episode inside the episode
            eps = [(float(rng.uniform(0.0, self.onset_fraction * self.duration)),
                    float(self.jam_median_duration * np.exp(rng.standard_normal())),
                    float(rng.uniform(lo, hi)))]
        for j, (start, length, sev) in enumerate(eps):
            move = rng.random() < self.jam_transient_share
            lead = float(rng.uniform(0.05, 0.3))
            d = max(length, lead + 0.1)
            a = transients - lead  # candidate starts: one per transient, kept if free
            others = [(b, b + e) for k, (b, e, _) in enumerate(eps) if k != j]
            free = (a >= 0.0) & (a < self.duration)
            for b, e in others:
                free &= (a + d <= b) | (a >= e)
            if move and free.any():
                eps[j] = (float(a[free][rng.integers(free.sum())]), d, sev)
        return sorted(eps)

    def draw_fault(self, rng: np.random.Generator, transients: np.ndarray | None = None,
                   weights: dict | None = None, onset: float | None = None) -> list[dict]:
        """One fault (scenario ``faults`` entries) of a kind drawn by ``weights`` (default
        ``fault_weights``), its severity in ``severity_range``, from ``rng``. ``transients``
        [s]: the load's transients, where jam episodes may be placed (see the module
        docstring); ``onset`` [s], if given, is its onset (a jam: one episode starting then,
        of a drawn duration) instead of a draw."""
        transients = np.zeros(0) if transients is None else np.asarray(transients, dtype=float)
        weights = self.fault_weights if weights is None else weights
        kinds = [k for k, w in weights.items() if w > 0]
        w = np.array([weights[k] for k in kinds], dtype=float)
        kind = kinds[rng.choice(len(kinds), p=w / w.sum())]
        lo, hi = self.severity_range
        if kind == "jamming":
            episodes = []
            spans = self._jams(rng, transients) if onset is None else \
                [(onset, float(self.jam_median_duration * np.exp(rng.standard_normal())), 0.0)]
            for a, d, _ in spans:
                friction, obstruction = self._makeup(rng)
                episodes.append({"start": a, "duration": d, "severity": friction, "obstruction": obstruction})
            return [{"kind": "jamming", "episodes": episodes}]
        if onset is None:
            onset = float(rng.uniform(0.0, self.onset_fraction * self.duration))
        if kind == "sensor":
            sk = _SENSOR_KINDS[rng.integers(len(_SENSOR_KINDS))]
            ch = CHANNELS[self.sensor_channels[rng.integers(len(self.sensor_channels))]]
            mag = float(rng.uniform(0.05, 0.2) * ch.nominal) if sk in ("sensor-bias", "sensor-drift") else 0.0
            if sk == "sensor-drift":
                mag /= 10.0  # per second: 0.5 .. 2 % of nominal per second
            return [{"kind": sk, "onset": onset, "sensor": ch.name, "magnitude": mag}]
        entry = {"kind": kind, "onset": onset, "severity": float(rng.uniform(lo, hi))}
        if kind == "erosion":
            entry["edge"] = "all"
        return [entry]

    def _second_fault(self, seed: int, first: dict, transients: np.ndarray) -> list[dict]:
        """The overlapping second fault of ``seed`` whose first fault is ``first`` (see the
        module docstring), or [] when the draw has none."""
        rng = np.random.default_rng([int(seed), 0x2F17])
        if not rng.random() < self.second_fault_share:
            return []
        group = "jamming" if first["kind"] == "jamming" else \
            ("sensor" if first["kind"] in _SENSOR_KINDS else first["kind"])
        weights = {k: w for k, w in self.fault_weights.items() if CLASS_OF[k] != CLASS_OF[group]}
        if not any(w > 0 for w in weights.values()):
            return []
        latest = self.onset_fraction * self.duration
        if first["kind"] == "jamming":
            early = [e for e in first["episodes"] if e["start"] <= latest]
            if not early:
                return []
            episode = early[rng.integers(len(early))]
            start, end = episode["start"], episode["start"] + episode["duration"]
        else:
            start, end = first["onset"], self.duration
        return self.draw_fault(rng, transients, weights, float(rng.uniform(start, min(end, latest))))

    def _temperature(self, seed: int, family: str) -> dict:
        """The oil temperature signal [°C] of ``seed`` (see the module docstring)."""
        rng = np.random.default_rng([int(seed), 0x7E4D])
        if family not in loads.MISSIONS:
            return {"kind": "constant", "value": round(float(rng.uniform(*self.steady_temperature_range)), 3)}
        t_op = float(rng.uniform(*self.temperature_range))
        t_cold = float(rng.uniform(*self.cold_soak_range))
        tau = float(rng.uniform(*self.warmup_time_range))
        start = float(rng.uniform(*self.flight_time_range))
        times = np.linspace(0.0, self.duration, 7)
        temp = t_op + (t_cold - t_op) * np.exp(-(start + times) / tau)
        return {"kind": "piecewise", "points": [[float(a), round(float(b), 3)] for a, b in zip(times, temp)]}

    def sample(self, seed: int) -> Scenario:
        """The scenario of ``seed`` (a non-negative integer)."""
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        rng = np.random.default_rng([int(seed), 0x5CE7])
        family = self.families[rng.integers(len(self.families))]
        cycles = loads.FAMILIES[family]
        name = cycles[rng.integers(len(cycles))]
        opening, speed = loads.cycle(name, rng, self.duration)
        transients = loads.transients(opening, self.duration)
        faults = [] if rng.random() < self.p_healthy else self.draw_fault(rng, transients)
        if faults and self.second_fault_share > 0:
            faults += self._second_fault(seed, faults[0], transients)
        return from_dict({
            "name": f"sampled-{seed}", "description": f"{name} load ({family} family), seed {seed}",
            "duration": self.duration, "output_rate": self.output_rate,
            "load_opening": opening, "speed": speed, "faults": faults,
            "oil_temperature": self._temperature(seed, family),
            "noise_seed": int(rng.integers(2**62)),
        })


#: Sampler classes by :meth:`SamplerConfig.class_name`: what a recorded file's sampler is
#: rebuilt from (every subclass registers itself when its module is imported).
SAMPLER_CLASSES: dict[str, type] = {SamplerConfig.class_name(): SamplerConfig}
