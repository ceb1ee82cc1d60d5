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

**A jam has two components** (:mod:`dynamics.blocks.compensator`): its severity is the
breakaway friction the contaminant adds (stiction, ``compensator.friction.breakaway``),
its ``obstruction`` the share of the supply metering edge it blocks
(``compensator.edge_supply.obstruction``, 0 .. 1), each 0 .. its maximum on its own: a
pure stiction jam (obstruction 0), a pure obstruction (severity 0) or both. A jam lodges
at once and clears over ``release`` seconds (default :data:`JAM_RELEASE`): both components
fall linearly to zero over the last ``release`` of each episode, as the particle is
ground down and washed out, instead of vanishing in an instant (at model 2.0, with the
stroking piston's mode still under-damped, a 25 N breakaway removed in a step threw the
held spool from stop to stop for about 40 ms; docs/benchmark.md, "Look-alikes").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dynamics import signals as sg

from .kinds import EROSION_EDGES, JAM_OBSTRUCTION, PER_PISTON, PHYSICAL, SENSOR

#: Default time [s] over which a jam clears at the end of each of its episodes.
JAM_RELEASE = 0.01


@dataclass(frozen=True)
class Episode:
    """One interval [start, start + duration) of constant severity (a jam's: its friction,
    with ``obstruction`` the share of the supply edge it blocks)."""

    start: float
    duration: float
    severity: float
    obstruction: float = 0.0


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
    obstruction: float = 0.0
    release: float | None = None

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
        if self.kind != "jamming":
            if self.obstruction or any(ep.obstruction for ep in self.episodes) or self.release is not None:
                raise ValueError(f"'obstruction' and 'release' are for jamming only, not {self.kind}")
            return
        for share in (self.obstruction, *(ep.obstruction for ep in self.episodes)):
            if not 0.0 <= share <= 1.0:
                raise ValueError(f"jamming: obstruction {share:g} out of range 0 .. 1 (the share of "
                                 "the supply edge blocked)")
        if self.ramp:
            raise ValueError("jamming: a jam lodges at once; 'ramp' is for progressive faults")
        lengths = [ep.duration for ep in self.episodes] or ([self.duration] if self.duration else [])
        if self.release is not None and not 0.0 < self.release <= min(lengths, default=36000.0):
            raise ValueError(f"jamming: release = {self.release:g} s: allowed (0, {min(lengths, default=36000.0):g}] "
                             "s (no longer than the jam)")

    @property
    def release_time(self) -> float:
        """Seconds over which this jam clears at the end of each episode (0: not a jam)."""
        if self.kind != "jamming":
            return 0.0
        return JAM_RELEASE if self.release is None else self.release

    @property
    def physical(self) -> bool:
        return self.kind in PHYSICAL

    def severity_signal(self) -> sg.Signal:
        """Severity s(t) of this event (0 when absent); built once (events are frozen)."""
        built = self.__dict__.get("_severity_signal")
        if built is None:
            built = self.__dict__["_severity_signal"] = self._build_severity_signal()
        return built

    def obstruction_signal(self) -> sg.Signal:
        """Share of the supply edge a jam blocks, o(t) (0 when absent or not a jam)."""
        return self._levels_signal("obstruction")

    def _window(self, start: float, duration: float, level: float) -> sg.Signal:
        """``level`` over [start, start + duration); a jam's falls to 0 over its release (a
        jam no longer than its release falls from its start)."""
        release = min(self.release_time, duration)
        if not release:
            return sg.window(start, duration, level)
        end = start + duration
        if release >= duration:
            return sg.points([(start, 0.0), (start, level), (end, 0.0)])
        return sg.points([(start, 0.0), (start, level), (end - release, level), (end, 0.0)])

    def _levels_signal(self, field: str) -> sg.Signal:
        """The signal of the episodes' (or the event's own) ``field``, ``severity`` or
        ``obstruction``, on the episode, window or step schedule."""
        if self.episodes:
            return sg.total([sg.constant(0.0)] + [self._window(ep.start, ep.duration, getattr(ep, field))
                                                  for ep in self.episodes])
        if self.duration is not None:
            return self._window(self.onset, self.duration, getattr(self, field))
        return sg.step(self.onset, 0.0, getattr(self, field))

    def _build_severity_signal(self) -> sg.Signal:
        if self.ramp and not self.episodes:
            pts = [(self.onset, 0.0), (self.onset, self.initial),
                   (self.onset + self.ramp, self.severity)]
            if self.duration is not None:
                end = self.onset + self.duration
                if end <= self.onset + self.ramp:
                    raise ValueError("a ramped fault's duration must exceed its ramp time")
                pts += [(end, self.severity), (end, 0.0)]
            return sg.points(pts)
        return self._levels_signal("severity")

    def label_severity(self, t) -> np.ndarray:
        """The severity labels carry at times ``t`` [s]: the schedule's, and for a jam the
        larger of its friction severity and its obstruction share (so a pure obstruction
        is not labelled severity 0)."""
        s = np.asarray(self.severity_signal()(t), dtype=np.float64)
        return np.maximum(s, self.obstruction_signal()(t)) if self.kind == "jamming" else s

    def intervals(self) -> list[tuple[float, float]]:
        """Active intervals [(start, end), ...]; end is inf for faults that never clear."""
        if self.episodes:
            return [(e.start, e.start + e.duration) for e in self.episodes
                    if e.severity != 0.0 or e.obstruction != 0.0]
        end = np.inf if self.duration is None else self.onset + self.duration
        return [(self.onset, end)] if self.severity != 0.0 or self.obstruction != 0.0 else []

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
        out = {p: delta for p in targets}
        if self.kind == "jamming" and (self.obstruction or any(ep.obstruction for ep in self.episodes)):
            out[JAM_OBSTRUCTION] = self.obstruction_signal()
        return out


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
