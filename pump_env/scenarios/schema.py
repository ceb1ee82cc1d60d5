"""The scenario file schema (YAML or JSON), validated with pydantic.

A scenario is the unit of reproducibility: everything that makes a run. Fields (SI):

``name`` (str), ``description`` (str), ``base`` (a built-in scenario to start from; the
file's fields replace the base's, key by key), ``duration`` [s] (0 < d <= 36000),
``output_rate`` [Hz] (1 .. 1e6), ``fidelity`` (``mean``, the cycle-averaged model;
``piston``: every piston resolved, :mod:`dynamics.fidelity`; or ``ripple``: the
mean-value model with the piston model's periodic ripple synthesised onto its signals,
:mod:`dynamics.ripple`; at both ``parameters`` may set ``piston_bank.count`` to 5 .. 13,
default 9), ``load_opening`` (a signal,
values 0 .. 1), ``speed`` (a signal [rad/s], values 0 .. 1500), ``oil_temperature`` (a
signal [°C], values −40 .. 135, default 60: sets the oil's viscosity and density),
``inlet_pressure`` (a signal [Pa gauge to the reservoir], values −0.95e5 .. 1e6, default 0,
the reservoir's: the pump's suction-port pressure; its absolute value must stay above the
oil's vapour pressure, ``fluid.vapour_pressure``), ``parameters`` (dotted
parameter name -> SI value, each within its documented range), ``modulations`` (a list:
``parameter`` plus a signal whose value is *added* to that modulable parameter), ``faults``
(a list of fault entries, below), ``noise_seed`` (int >= 0: seeds the sensor noise),
``sensors`` (``channels`` and ``sample_rate`` [Hz] of the sensor suite; an environment
fills it in with its own, and refuses to replay a scenario recorded with another).

A fault entry has ``kind`` (one of :data:`faults.kinds.KIND_NAMES`), ``onset`` [s],
optional ``duration`` [s] (absent: the fault never clears), and either ``severity``
(normalised, 0 .. the kind's maximum) or ``value`` (the degraded parameter's value in SI
units: N of added breakaway for jamming, m of edge radius, film or clearance, N m of
cradle friction); optional ``ramp`` [s] (grow from ``initial`` severity to full over that
time); or instead an ``episodes`` list of {``start``, ``duration``, ``severity``|``value``}.
Jamming also takes ``obstruction`` (0 .. 1, default 0: the share of the supply metering
edge the contaminant blocks, apart from the friction its severity adds; an episode may
give its own) and ``release`` [s] (default 0.01: both fall to zero over the last
``release`` of each episode; :mod:`faults.schedules`). Erosion takes ``edge`` (all, supply, feed, return); slipper and piston wear take
``piston`` (1 .. N: that piston's gap grows by what the severity gives, the others stay
new; absent: every piston), at piston or ripple fidelity (where the mean-value model
runs with the gap that leaks as much and the worn piston's own ripple is synthesised,
:class:`dynamics.ripple.WearTable`); sensor faults take ``sensor`` (a
signal name) and ``magnitude`` (reading units; per second for drift).

A signal is a mapping with ``kind`` and that kind's fields:

* ``constant``: ``value``
* ``step``: ``at`` [s], ``before``, ``after``
* ``window``: ``start`` [s], ``duration`` [s], ``value``, ``base`` (default 0)
* ``ramp``: ``start`` [s], ``end`` [s], ``before``, ``after``
* ``steps``: ``initial``, ``steps`` (list of [t, value]: a step to value at t)
* ``piecewise``: ``points`` (list of [t, value], linear in between; repeat t for a step)
* ``sweep-and-pulse``: the paper's erosion load: ``high`` -> ``low`` -> ``high`` as a
  triangle from ``start`` over ``sweep_time`` [s], plus rectangular pulses of
  ``pulse_amplitude`` every ``pulse_period`` [s], ``pulse_width`` [s] long, from
  ``pulse_start`` [s] to ``pulse_end`` [s]
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_validator

from dynamics import signals as sg
from dynamics.layout import INPUT_SPECS, MODULATED, SIGNAL_NAMES, parameter_vector
from dynamics.layout import piston_layout
from dynamics.simulator import Case, check_input
from faults import labels as fault_labels
from dynamics.pump import PISTON_COUNTS
from faults.kinds import EROSION_EDGES, KIND_NAMES, PER_PISTON, PHYSICAL
from faults.schedules import Episode, FaultEvent

#: Numbers are strict: True/False (YAML's yes/no) or a quoted "60" is refused, not read as 1 or 60.
Time = Annotated[float, Field(ge=0.0, le=36000.0, allow_inf_nan=False, strict=True)]
Finite = Annotated[float, Field(allow_inf_nan=False, strict=True)]


#: Pistons of a piston-fidelity scenario that does not set ``piston_bank.count``.
DEFAULT_PISTONS = 9

#: Most breakpoints one signal of a scenario may have (a sweep's pulses, a fault's
#: episodes, a piecewise signal): bounds the work and memory a small file can demand.
MAX_POINTS = 40_000
#: Most entries in a scenario's ``faults`` and in its ``modulations`` lists (each builds
#: signals and labels; a flight's worth of faults is a handful).
MAX_ENTRIES = 256


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _SignalBase(_Strict):
    """A signal spec; :meth:`build` makes its signal once (specs are frozen)."""

    _built: sg.Signal | None = PrivateAttr(default=None)

    def build(self) -> sg.Signal:
        if self._built is None:
            object.__setattr__(self, "_built", self._make())
        return self._built


class Constant(_SignalBase):
    kind: Literal["constant"]
    value: Finite

    def _make(self) -> sg.Signal:
        return sg.constant(self.value)


class Step(_SignalBase):
    kind: Literal["step"]
    at: Time
    before: Finite
    after: Finite

    def _make(self) -> sg.Signal:
        return sg.step(self.at, self.before, self.after)


class Window(_SignalBase):
    kind: Literal["window"]
    start: Time
    duration: Annotated[float, Field(gt=0.0, le=36000.0)]
    value: Finite
    base: Finite = 0.0

    def _make(self) -> sg.Signal:
        return sg.window(self.start, self.duration, self.value, self.base)


class Ramp(_SignalBase):
    kind: Literal["ramp"]
    start: Time
    end: Time
    before: Finite
    after: Finite

    @model_validator(mode="after")
    def _order(self):
        if self.end < self.start:
            raise ValueError(f"ramp end ({self.end}) must not precede start ({self.start})")
        return self

    def _make(self) -> sg.Signal:
        return sg.ramp(self.start, self.end, self.before, self.after)


class Steps(_SignalBase):
    kind: Literal["steps"]
    initial: Finite
    steps: list[tuple[Time, Finite]] = Field(min_length=1, max_length=MAX_POINTS // 2)

    @field_validator("steps")
    @classmethod
    def _increasing(cls, v):
        times = [t for t, _ in v]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("step times must increase strictly")
        return v

    def _make(self) -> sg.Signal:
        pts, level = [], self.initial
        for t, value in self.steps:
            pts += [(t, level), (t, value)]
            level = value
        return sg.points(pts)


class Piecewise(_SignalBase):
    kind: Literal["piecewise"]
    points: list[tuple[Time, Finite]] = Field(min_length=1, max_length=MAX_POINTS)

    @field_validator("points")
    @classmethod
    def _ordered(cls, v):
        times = [t for t, _ in v]
        if any(b < a for a, b in zip(times, times[1:])):
            raise ValueError("point times must not decrease")
        return v

    def _make(self) -> sg.Signal:
        return sg.points(self.points)


class SweepAndPulse(_SignalBase):
    kind: Literal["sweep-and-pulse"]
    start: Time = 0.0
    sweep_time: Annotated[float, Field(gt=0.0, le=36000.0)]
    high: Finite = 0.9
    low: Finite = 0.0
    pulse_amplitude: Finite = 0.1
    pulse_period: Annotated[float, Field(gt=0.0, le=3600.0)] = 2.0
    pulse_width: Annotated[float, Field(gt=0.0, le=3600.0)] = 0.2
    pulse_start: Time = 0.0
    pulse_end: Time = 0.0

    @model_validator(mode="after")
    def _fits(self):
        if self.pulse_end < self.pulse_start:
            raise ValueError(f"pulse_end ({self.pulse_end} s) must not precede pulse_start ({self.pulse_start} s)")
        if self.pulse_width >= self.pulse_period:
            raise ValueError(f"pulse_width ({self.pulse_width} s) must be shorter than "
                             f"pulse_period ({self.pulse_period} s)")
        for name in ("pulse_period", "pulse_width"):
            if self.pulse_end + getattr(self, name) == self.pulse_end:
                raise ValueError(f"{name} ({getattr(self, name):g} s) is below the time resolution at "
                                 f"pulse_end ({self.pulse_end:g} s): give at least "
                                 f"{np.spacing(self.pulse_end) * 4:.3g} s")
        pulses = max(0.0, (self.pulse_end - self.pulse_start) / self.pulse_period) + 1
        if 4 * pulses > MAX_POINTS:
            raise ValueError(f"{pulses:.0f} pulses (pulse_start .. pulse_end every pulse_period): at most "
                             f"{MAX_POINTS // 4} allowed")
        return self

    def _make(self) -> sg.Signal:
        mid = self.start + 0.5 * self.sweep_time
        sweep = sg.points([(self.start, self.high), (mid, self.low),
                           (self.start + self.sweep_time, self.high)])
        # the pulses never overlap (width < period): one signal of all of them, then one sum
        pts = []
        t = self.pulse_start
        most = int((self.pulse_end - self.pulse_start) / self.pulse_period) + 2  # a bound the loop cannot pass
        while t + self.pulse_width <= self.pulse_end + 1e-12 and len(pts) < 4 * most:
            end = t + self.pulse_width
            pts += [(t, 0.0), (t, self.pulse_amplitude), (end, self.pulse_amplitude), (end, 0.0)]
            t += self.pulse_period
        return sweep + sg.points(pts) if pts else sweep


SignalSpec = Annotated[Union[Constant, Step, Window, Ramp, Steps, Piecewise, SweepAndPulse],
                       Field(discriminator="kind")]


class Modulation(_Strict):
    """A signal added to one modulable parameter (``parameter`` is its dotted name)."""

    parameter: str
    signal: SignalSpec

    @field_validator("parameter")
    @classmethod
    def _modulable(cls, v):
        # one piston's gaps are modulable too, at piston or ripple fidelity (the scenario checks the count)
        if v not in MODULATED and v not in _PER_PISTON_MODULATED:
            raise ValueError(f"{v!r} is not a modulable parameter; allowed: {', '.join(MODULATED)} "
                             "(and piston_K.slipper_wear, piston_K.bore_wear at piston or ripple fidelity)")
        return v


_PER_PISTON_MODULATED = {f"piston_{k}.{name}" for k in range(1, PISTON_COUNTS.stop)
                         for name in PER_PISTON.values()}


def _severity(kind: str, severity: float | None, value: float | None) -> float:
    """Severity from exactly one of ``severity`` or ``value``, range-checked for ``kind``."""
    if kind not in PHYSICAL:
        if severity is not None or value is not None:
            raise ValueError("sensor faults take 'magnitude', not severity or value")
        return 1.0
    spec = PHYSICAL[kind]
    if (severity is None) == (value is None):
        raise ValueError(f"give exactly one of 'severity' (0 .. {spec.max_severity:g}) or "
                         f"'value' ({spec.unit})")
    s = spec.severity_of(value) if value is not None else severity
    if not (np.isfinite(s) and 0.0 <= s <= spec.max_severity):
        lo = spec.healthy
        hi = spec.healthy + spec.max_severity * (spec.at_full - spec.healthy)
        raise ValueError(f"{kind}: severity {s:g} out of range 0 .. {spec.max_severity:g} "
                         f"(value {lo:g} .. {hi:g} {spec.unit})")
    return float(s)


Share = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False, strict=True)]


class EpisodeSpec(_Strict):
    start: Time
    duration: Annotated[float, Field(gt=0.0, le=36000.0)]
    severity: float | None = None
    value: float | None = None
    obstruction: Share | None = None


class FaultSpec(_Strict):
    """One fault entry of a scenario file (see the module docstring)."""

    kind: str
    onset: Time = 0.0
    duration: Annotated[float, Field(gt=0.0, le=36000.0)] | None = None
    severity: float | None = None
    value: float | None = None
    ramp: Annotated[float, Field(gt=0.0, le=36000.0)] | None = None
    initial: Annotated[float, Field(ge=0.0)] = 0.0
    episodes: list[EpisodeSpec] = Field(default_factory=list, max_length=MAX_POINTS // 4)
    edge: str = "all"
    sensor: str | None = None
    magnitude: Finite = 0.0
    piston: Annotated[int, Field(ge=1, le=PISTON_COUNTS.stop - 1, strict=True)] | None = None
    obstruction: Share | None = None
    release: Annotated[float, Field(gt=0.0, le=36000.0, allow_inf_nan=False)] | None = None
    _event: FaultEvent | None = PrivateAttr(default=None)

    @field_validator("kind", "edge", "sensor")
    @classmethod
    def _one_of(cls, v, info):
        allowed, what = {"kind": (KIND_NAMES, "unknown fault kind"), "edge": (EROSION_EDGES, "edge"),
                         "sensor": (SIGNAL_NAMES, "sensor")}[info.field_name]
        if v is not None and v not in allowed:
            raise ValueError(f"{what} {v!r} is not allowed; allowed: {', '.join(allowed)}")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        self.event()
        return self

    def event(self) -> FaultEvent:
        """The :class:`faults.FaultEvent` this entry describes (raises ValueError if bad);
        built once (entries are frozen)."""
        if self._event is None:
            object.__setattr__(self, "_event", self._make_event())
        return self._event

    def _make_event(self) -> FaultEvent:
        if self.kind not in PHYSICAL and self.sensor is None:
            raise ValueError(f"{self.kind} needs 'sensor' (the signal it acts on)")
        if self.kind in PHYSICAL and self.sensor is not None:
            raise ValueError(f"'sensor' is only for sensor faults; {self.kind} acts on the pump itself")
        if self.episodes:
            if self.severity is not None or self.value is not None:
                raise ValueError("give 'episodes' or a severity/value, not both")
            share = self.obstruction or 0.0
            eps = tuple(Episode(e.start, e.duration, _severity(self.kind, e.severity, e.value),
                                share if e.obstruction is None else e.obstruction)
                        for e in self.episodes)
            return FaultEvent(self.kind, episodes=eps, edge=self.edge, sensor=self.sensor,
                              magnitude=self.magnitude, piston=self.piston, release=self.release)
        return FaultEvent(self.kind, onset=self.onset, duration=self.duration,
                          severity=_severity(self.kind, self.severity, self.value),
                          ramp=self.ramp, initial=self.initial, edge=self.edge,
                          sensor=self.sensor, magnitude=self.magnitude, piston=self.piston,
                          obstruction=self.obstruction or 0.0, release=self.release)


class SensorSpec(_Strict):
    """The sensor suite a scenario was recorded with (:mod:`pump_env.sensors`)."""

    channels: list[str] = Field(min_length=1)
    sample_rate: Annotated[float, Field(gt=0.0, le=1e6)] | None = None

    @field_validator("channels")
    @classmethod
    def _known_channels(cls, v):
        from ..sensors import CHANNELS

        bad = [c for c in v if c not in CHANNELS]
        if bad:
            raise ValueError(f"unknown sensor channel(s) {bad}; allowed: {', '.join(CHANNELS)}")
        return v


class Scenario(_Strict):
    """A validated scenario; :meth:`case` turns it into a simulator case."""

    name: str = "custom"
    description: str = ""
    base: str | None = None
    duration: Annotated[float, Field(gt=0.0, le=36000.0, allow_inf_nan=False, strict=True)]
    output_rate: Annotated[float, Field(ge=1.0, le=1e6, allow_inf_nan=False, strict=True)] = 1000.0
    fidelity: Literal["mean", "piston", "ripple"] = "mean"
    load_opening: SignalSpec = Constant(kind="constant", value=1.0)
    speed: SignalSpec = Constant(kind="constant", value=INPUT_SPECS["shaft.speed"][3])
    oil_temperature: SignalSpec = Constant(kind="constant", value=INPUT_SPECS["fluid.temperature"][3])
    inlet_pressure: SignalSpec = Constant(kind="constant", value=INPUT_SPECS["inlet.pressure"][3])
    parameters: dict[str, float] = Field(default_factory=dict)
    modulations: list[Modulation] = Field(default_factory=list, max_length=MAX_ENTRIES)
    faults: list[FaultSpec] = Field(default_factory=list, max_length=MAX_ENTRIES)
    noise_seed: Annotated[int, Field(ge=0, lt=2**63, strict=True)] = 0
    sensors: SensorSpec | None = None
    _case: Case | None = PrivateAttr(default=None)

    @field_validator("load_opening")
    @classmethod
    def _opening_range(cls, v):
        check_input("load_circuit.opening", v.build())
        return v

    @field_validator("speed")
    @classmethod
    def _speed_range(cls, v):
        check_input("shaft.speed", v.build())
        return v

    @field_validator("oil_temperature")
    @classmethod
    def _temperature_range(cls, v):
        check_input("fluid.temperature", v.build())
        return v

    @field_validator("inlet_pressure")
    @classmethod
    def _inlet_range(cls, v):
        check_input("inlet.pressure", v.build())
        return v

    @field_validator("parameters")
    @classmethod
    def _parameters(cls, v, info):
        fidelity = info.data.get("fidelity")
        if fidelity in ("piston", "ripple"):
            count = v.get("piston_bank.count", DEFAULT_PISTONS)
            if count not in PISTON_COUNTS:
                raise ValueError(f"'piston_bank.count' = {count!r}: {fidelity} fidelity allows "
                                 f"{PISTON_COUNTS.start} .. {PISTON_COUNTS.stop - 1}")
        if fidelity == "piston":
            piston_layout(int(count)).parameter_vector(v)
        else:
            parameter_vector(v)
        return v

    @property
    def pistons(self) -> int | None:
        """The piston count at piston fidelity (None at the other fidelities)."""
        if self.fidelity != "piston":
            return None
        return int(self.parameters.get("piston_bank.count", DEFAULT_PISTONS))

    @property
    def ripple_pistons(self) -> int | None:
        """The piston count whose ripple is synthesised at ripple fidelity (else None)."""
        if self.fidelity != "ripple":
            return None
        return int(self.parameters.get("piston_bank.count", DEFAULT_PISTONS))

    @model_validator(mode="after")
    def _modulated_ranges(self):
        count = self.pistons or self.ripple_pistons
        for k, f in enumerate(self.faults):
            if f.piston is not None and count is None:
                raise ValueError(f"faults.{k}: 'piston' (one piston's wear) needs fidelity: piston or ripple; "
                                 "at mean-value fidelity the pistons are one cycle-averaged bank")
            if f.piston is not None and f.piston > count:
                raise ValueError(f"faults.{k}: piston {f.piston} of a {count}-piston pump: allowed 1 .. {count}")
        for k, f in enumerate(self.faults):
            starts = [e.start for e in f.episodes] if f.episodes else [f.onset]
            if min(starts) >= self.duration:
                raise ValueError(f"faults.{k}: onset {min(starts):g} s is not before the end of the "
                                 f"scenario ({self.duration:g} s): the fault would never appear")
        self._case_of_model().validate()
        return self

    def fault_events(self) -> list[FaultEvent]:
        return [f.event() for f in self.faults]

    def modulation_signals(self) -> dict[str, sg.Signal]:
        """Summed modulation signal per parameter: explicit modulations and the physical
        faults' (several entries on one parameter add)."""
        parts = [(m.parameter, m.signal.build()) for m in self.modulations]
        parts += [item for ev in self.fault_events() for item in ev.modulations().items()]
        grouped: dict[str, list[sg.Signal]] = {}
        for name, s in parts:
            grouped.setdefault(name, []).append(s)
        return {name: sg.total(sigs) for name, sigs in grouped.items()}

    def labels(self, t) -> dict[str, np.ndarray]:
        """Per-sample ground truth of this scenario's faults at times ``t`` (:mod:`faults.labels`)."""
        return fault_labels(self.fault_events(), t)

    def case(self, with_table: bool = True) -> Case:
        """The simulator case (a fresh one each call: its dicts may be edited). At ripple
        fidelity it carries the ripple table of its pump
        (:func:`dynamics.ripple_build.table_for`: read from the cache, or built there
        on first use, which takes minutes, with a progress bar), unless ``with_table`` is
        False (validation, and the envs, which hold the table themselves)."""
        c = self._case_of_model()
        if self.fidelity == "ripple" and with_table:
            from dynamics.ripple_build import table_for
            from dynamics.ripple_wear import with_wear

            c.ripple = table_for(self.ripple_pistons, c.parameters)
            if c.worn:
                c.ripple = with_wear(c.ripple, c.parameters)
        return c

    def _case_of_model(self) -> Case:
        """:meth:`case` without a ripple table (what validation checks). Built once: the
        scenario is frozen, so the signals validation built are kept."""
        if self._case is None:
            modulations = self.modulation_signals()
            # at ripple fidelity one piston's wear is a worn piston of the case, not a modulation
            worn = {n: modulations.pop(n) for n in list(modulations) if n in _PER_PISTON_MODULATED} \
                if self.fidelity == "ripple" else {}
            object.__setattr__(self, "_case", Case(
                duration=self.duration,
                output_rate=self.output_rate,
                inputs={"load_circuit.opening": self.load_opening.build(),
                        "shaft.speed": self.speed.build(),
                        "fluid.temperature": self.oil_temperature.build(),
                        "inlet.pressure": self.inlet_pressure.build()},
                modulations=modulations,
                parameters=dict(self.parameters),
                pistons=self.pistons,
                worn=worn,
            ))
        c = self._case
        return Case(duration=c.duration, output_rate=c.output_rate, inputs=dict(c.inputs),
                    modulations=dict(c.modulations), parameters=dict(c.parameters),
                    pistons=c.pistons, worn=dict(c.worn))

    def modulation_windows(self) -> list[tuple[float, float]]:
        """Time spans [s] in which any modulation or fault is active (for shading plots)."""
        t = np.linspace(0.0, self.duration, int(self.duration * 2000) + 1)
        active = self.labels(t)["active"].any(axis=1)
        for s in self.modulation_signals().values():
            active |= s(t) != 0.0
        return sg.active_spans(t, active)


class ScenarioError(ValueError):
    """A scenario that fails validation; the message names each bad field."""


def format_errors(err: ValidationError) -> str:
    lines = []
    for e in err.errors():
        loc = ".".join(str(x) for x in _without_tags(e["loc"])) or "(scenario)"
        msg = e["msg"].removeprefix("Value error, ")
        lines.append(f"  field '{loc}': {msg}")
    return "invalid scenario:\n" + "\n".join(lines)


_KINDS = {"constant", "step", "window", "ramp", "steps", "piecewise", "sweep-and-pulse"}


def _without_tags(loc) -> list:
    """An error location without the signal-kind tags pydantic inserts after a signal
    field (a field may share a kind's name: ``steps`` of a ``steps`` signal is kept)."""
    out, tagged = [], False
    for x in loc:
        if isinstance(x, str) and x in _KINDS and not tagged:
            tagged = True
            continue
        tagged = False
        out.append(x)
    return out


def validate(data: dict) -> Scenario:
    """Validate a scenario mapping; raise :class:`ScenarioError` naming every bad field."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_errors(err)) from None
