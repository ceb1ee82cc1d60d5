"""The scenario file schema (YAML or JSON), validated with pydantic.

A scenario is the unit of reproducibility: everything that makes a run. Fields (SI):

``name`` (str), ``description`` (str), ``base`` (a built-in scenario to start from; the
file's fields replace the base's, key by key), ``duration`` [s] (0 < d <= 36000),
``output_rate`` [Hz] (1 .. 1e6), ``fidelity`` (``mean``), ``load_opening`` (a signal,
values 0 .. 1), ``speed`` (a signal [rad/s], values 0 .. 1500), ``parameters`` (dotted
parameter name -> SI value, each within its documented range), ``modulations`` (a list:
``parameter`` plus a signal whose value is *added* to that modulable parameter).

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
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from dynamics import signals as sg
from dynamics.layout import INPUT_SPECS, MODULATED, parameter_vector
from dynamics.simulator import Case, check_input

Time = Annotated[float, Field(ge=0.0, le=36000.0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Constant(_Strict):
    kind: Literal["constant"]
    value: Finite

    def build(self) -> sg.Signal:
        return sg.constant(self.value)


class Step(_Strict):
    kind: Literal["step"]
    at: Time
    before: Finite
    after: Finite

    def build(self) -> sg.Signal:
        return sg.step(self.at, self.before, self.after)


class Window(_Strict):
    kind: Literal["window"]
    start: Time
    duration: Annotated[float, Field(gt=0.0, le=36000.0)]
    value: Finite
    base: Finite = 0.0

    def build(self) -> sg.Signal:
        return sg.window(self.start, self.duration, self.value, self.base)


class Ramp(_Strict):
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

    def build(self) -> sg.Signal:
        return sg.ramp(self.start, self.end, self.before, self.after)


class Steps(_Strict):
    kind: Literal["steps"]
    initial: Finite
    steps: list[tuple[Time, Finite]] = Field(min_length=1)

    @field_validator("steps")
    @classmethod
    def _increasing(cls, v):
        times = [t for t, _ in v]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("step times must increase strictly")
        return v

    def build(self) -> sg.Signal:
        pts, level = [], self.initial
        for t, value in self.steps:
            pts += [(t, level), (t, value)]
            level = value
        return sg.points(pts)


class Piecewise(_Strict):
    kind: Literal["piecewise"]
    points: list[tuple[Time, Finite]] = Field(min_length=1)

    @field_validator("points")
    @classmethod
    def _ordered(cls, v):
        times = [t for t, _ in v]
        if any(b < a for a, b in zip(times, times[1:])):
            raise ValueError("point times must not decrease")
        return v

    def build(self) -> sg.Signal:
        return sg.points(self.points)


class SweepAndPulse(_Strict):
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
        if self.pulse_width >= self.pulse_period:
            raise ValueError(f"pulse_width ({self.pulse_width} s) must be shorter than "
                             f"pulse_period ({self.pulse_period} s)")
        return self

    def build(self) -> sg.Signal:
        mid = self.start + 0.5 * self.sweep_time
        sweep = sg.points([(self.start, self.high), (mid, self.low),
                           (self.start + self.sweep_time, self.high)])
        t = self.pulse_start
        while t + self.pulse_width <= self.pulse_end + 1e-12:
            sweep = sweep + sg.window(t, self.pulse_width, self.pulse_amplitude)
            t += self.pulse_period
        return sweep


SignalSpec = Annotated[Union[Constant, Step, Window, Ramp, Steps, Piecewise, SweepAndPulse],
                       Field(discriminator="kind")]


class Modulation(_Strict):
    """A signal added to one modulable parameter (``parameter`` is its dotted name)."""

    parameter: str
    signal: SignalSpec

    @field_validator("parameter")
    @classmethod
    def _modulable(cls, v):
        if v not in MODULATED:
            raise ValueError(f"{v!r} is not a modulable parameter; allowed: {', '.join(MODULATED)}")
        return v


class Scenario(_Strict):
    """A validated scenario; :meth:`case` turns it into a simulator case."""

    name: str = "custom"
    description: str = ""
    base: str | None = None
    duration: Annotated[float, Field(gt=0.0, le=36000.0, allow_inf_nan=False)]
    output_rate: Annotated[float, Field(ge=1.0, le=1e6, allow_inf_nan=False)] = 1000.0
    fidelity: Literal["mean"] = "mean"
    load_opening: SignalSpec = Constant(kind="constant", value=1.0)
    speed: SignalSpec = Constant(kind="constant", value=INPUT_SPECS["shaft.speed"][3])
    parameters: dict[str, float] = Field(default_factory=dict)
    modulations: list[Modulation] = Field(default_factory=list)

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

    @field_validator("parameters")
    @classmethod
    def _parameters(cls, v):
        parameter_vector(v)
        return v

    @model_validator(mode="after")
    def _modulated_ranges(self):
        self.case().validate()
        return self

    def modulation_signals(self) -> dict[str, sg.Signal]:
        """Summed modulation signal per parameter (several entries on one parameter add)."""
        out: dict[str, sg.Signal] = {}
        for m in self.modulations:
            s = m.signal.build()
            out[m.parameter] = out[m.parameter] + s if m.parameter in out else s
        return out

    def case(self) -> Case:
        return Case(
            duration=self.duration,
            output_rate=self.output_rate,
            inputs={"load_circuit.opening": self.load_opening.build(),
                    "shaft.speed": self.speed.build()},
            modulations=self.modulation_signals(),
            parameters=dict(self.parameters),
        )

    def modulation_windows(self) -> list[tuple[float, float]]:
        """Time spans [s] in which any modulation is non-zero (for shading plots)."""
        t = np.linspace(0.0, self.duration, int(self.duration * 2000) + 1)
        active = np.zeros_like(t, dtype=bool)
        for s in self.modulation_signals().values():
            active |= s(t) != 0.0
        return sg.active_spans(t, active)


class ScenarioError(ValueError):
    """A scenario that fails validation; the message names each bad field."""


def format_errors(err: ValidationError) -> str:
    lines = []
    for e in err.errors():
        loc = ".".join(str(x) for x in e["loc"] if not (isinstance(x, str) and x in _KINDS)) or "(scenario)"
        msg = e["msg"].removeprefix("Value error, ")
        lines.append(f"  field '{loc}': {msg}")
    return "invalid scenario:\n" + "\n".join(lines)


_KINDS = {"constant", "step", "window", "ramp", "steps", "piecewise", "sweep-and-pulse"}


def validate(data: dict) -> Scenario:
    """Validate a scenario mapping; raise :class:`ScenarioError` naming every bad field."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_errors(err)) from None
