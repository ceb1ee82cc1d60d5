"""Fault schedules: when a fault is present and how severe, as a severity signal s(t).

Kinds of schedule (all piecewise linear, built on :class:`dynamics.signals.Signal`):

* ``step``: severity from ``onset`` on;
* ``window``: severity over [onset, onset + duration);
* ``ramp``: grows linearly from ``initial`` (default 0) at ``onset`` to severity at
  ``onset + ramp``, then holds (until ``onset + duration`` if a duration is given) —
  progressive wear within a run;
* ``episodes``: intermittent episodes, a list of (start, duration, severity).

A :class:`FaultEvent` is a kind, a schedule and the kind's target (erosion: which edge;
slipper and piston wear: one piston, at piston fidelity; sensor faults: which signal).
Several events compose: modulations of one parameter add.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dynamics import signals as sg

from .kinds import EROSION_EDGES, PER_PISTON, PHYSICAL, SENSOR


@dataclass(frozen=True)
class Episode:
    """One interval [start, start + duration) of constant severity."""

    start: float
    duration: float
    severity: float


@dataclass(frozen=True)
class FaultEvent:
    """A fault kind on a schedule. Times [s]; severity normalised (see :mod:`faults.kinds`).

    ``episodes`` (intermittent faults) replaces onset/duration/severity when given. For
    ``sensor-*`` kinds, ``magnitude`` is in the reading's unit (per second for drift) and
    ``sensor`` names the signal.
    """

    kind: str
    onset: float = 0.0
    duration: float | None = None
    severity: float = 1.0
    ramp: float | None = None
    initial: float = 0.0
    episodes: tuple[Episode, ...] = ()
    edge: str = "all"
    sensor: str | None = None
    magnitude: float = 0.0
    piston: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in PHYSICAL and self.kind not in SENSOR:
            raise ValueError(f"unknown fault kind {self.kind!r}; kinds: {', '.join(tuple(PHYSICAL) + tuple(SENSOR))}")
        if self.edge not in EROSION_EDGES:
            raise ValueError(f"edge {self.edge!r}: allowed {', '.join(EROSION_EDGES)}")
        if self.kind in SENSOR and not self.sensor:
            raise ValueError(f"fault kind {self.kind!r} needs the 'sensor' it acts on")
        if self.piston is not None:
            if self.kind not in PER_PISTON:
                raise ValueError(f"'piston' is for {' and '.join(PER_PISTON)} only, not {self.kind}")
            if not 1 <= self.piston <= 13:
                raise ValueError(f"piston = {self.piston!r}: allowed 1 .. 13 (and at most the pump's count)")

    @property
    def physical(self) -> bool:
        return self.kind in PHYSICAL

    def severity_signal(self) -> sg.Signal:
        """Severity s(t) of this event (0 when absent); built once (events are frozen)."""
        built = self.__dict__.get("_severity_signal")
        if built is None:
            built = self.__dict__["_severity_signal"] = self._build_severity_signal()
        return built

    def _build_severity_signal(self) -> sg.Signal:
        if self.episodes:
            return sg.total([sg.constant(0.0)] + [sg.window(ep.start, ep.duration, ep.severity)
                                                  for ep in self.episodes])
        if self.ramp:
            pts = [(self.onset, 0.0), (self.onset, self.initial),
                   (self.onset + self.ramp, self.severity)]
            if self.duration is not None:
                end = self.onset + self.duration
                if end <= self.onset + self.ramp:
                    raise ValueError("a ramped fault's duration must exceed its ramp time")
                pts += [(end, self.severity), (end, 0.0)]
            return sg.points(pts)
        if self.duration is not None:
            return sg.window(self.onset, self.duration, self.severity)
        return sg.step(self.onset, 0.0, self.severity)

    def intervals(self) -> list[tuple[float, float]]:
        """Active intervals [(start, end), ...]; end is inf for faults that never clear."""
        if self.episodes:
            return [(e.start, e.start + e.duration) for e in self.episodes if e.severity != 0.0]
        end = np.inf if self.duration is None else self.onset + self.duration
        return [(self.onset, end)] if self.severity != 0.0 else []

    def modulations(self) -> dict[str, sg.Signal]:
        """Parameter -> added-value signal [SI] for the simulator (empty for sensor faults)."""
        if not self.physical:
            return {}
        kind = PHYSICAL[self.kind]
        s = self.severity_signal()
        scale = kind.delta(1.0)
        delta = sg.Signal(s.times, tuple(v * scale for v in s.values))
        if self.piston is not None:  # the same gap growth on one piston only
            targets = (f"piston_{self.piston}.{PER_PISTON[self.kind]}",)
        elif self.kind == "erosion":
            targets = EROSION_EDGES[self.edge]
        else:
            targets = kind.parameters
        return {p: delta for p in targets}


@dataclass
class FaultSet:
    """Several fault events at once; their modulations compose by addition."""

    events: list[FaultEvent] = field(default_factory=list)

    def modulations(self) -> dict[str, sg.Signal]:
        parts: dict[str, list[sg.Signal]] = {}
        for ev in self.events:
            for name, sig in ev.modulations().items():
                parts.setdefault(name, []).append(sig)
        return {name: sg.total(sigs) for name, sigs in parts.items()}
