"""Piecewise-linear time signals: the inputs and parameter modulations of a simulation.

A :class:`Signal` is a list of breakpoints (t [s], value); between breakpoints it is
linear, before the first and after the last it is constant. Two breakpoints at the same
time make a step: the first value holds up to that time, the second from it on. The
integrator lands a step on every breakpoint, so steps and kinks are exact.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Signal:
    """A piecewise-linear signal; build it with the constructors below."""

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        # plain Python: most signals have a handful of points, and this runs at every reset
        t, v = self.times, self.values
        if len(t) != len(v) or not t:
            raise ValueError("a signal needs as many times as values, at least one")
        if not all(map(math.isfinite, t)) or not all(map(math.isfinite, v)):
            raise ValueError("signal times and values must be finite")
        for a, b in zip(t, t[1:]):
            if b < a:
                raise ValueError("signal times must not decrease")
        for a, b, c in zip(t, t[1:], t[2:]):
            if a == b == c:
                raise ValueError("at most two breakpoints may share a time (one step)")

    def __call__(self, t) -> np.ndarray:
        """Values at times ``t`` (right limit at a step); a float for a float ``t``."""
        if isinstance(t, float):
            return self._at(t)
        t = np.asarray(t, dtype=float)
        times = np.asarray(self.times)
        values = np.asarray(self.values)
        j = np.searchsorted(times, t, side="right") - 1
        j = np.clip(j, 0, len(times) - 1)
        nxt = np.minimum(j + 1, len(times) - 1)
        t0, t1 = times[j], times[nxt]
        span = np.where(t1 > t0, t1 - t0, 1.0)
        s = np.where((t1 > t0) & (t >= t0), (t - t0) / span, 0.0)
        out = values[j] + s * (values[nxt] - values[j])
        return np.where(t < times[0], values[0], out)

    def __add__(self, other: "Signal") -> "Signal":
        """Sum of two signals (faults that modulate one parameter compose by addition)."""
        return total([self, other])

    def _at(self, t: float) -> float:
        """The value at one time, in plain Python (the same arithmetic as the array path)."""
        times, values = self.times, self.values
        j = bisect.bisect_right(times, t) - 1
        if t < times[0] or j < 0:
            return float(values[0])
        if j >= len(times) - 1:
            return float(values[-1])
        t0, t1 = times[j], times[j + 1]
        if t1 > t0:
            return float(values[j] + (t - t0) / (t1 - t0) * (values[j + 1] - values[j]))
        return float(values[j])

    @property
    def low(self) -> float:
        return float(min(self.values))

    @property
    def high(self) -> float:
        return float(max(self.values))


def total(signals) -> Signal:
    """Sum of any number of signals in one pass over the union of their breakpoints
    (adding k signals pairwise would cost k passes over a growing list)."""
    signals = list(signals)
    if len(signals) == 1:
        return signals[0]
    return combine(signals, _added)


def _added(*parts: np.ndarray) -> np.ndarray:
    out = np.zeros(parts[0].size)
    for p in parts:
        out += p
    return out


def combine(signals, fn, pieces: int = 1) -> Signal:
    """The signal ``fn(s₁(t), s₂(t), ...)`` of ``signals`` (``fn`` takes and returns
    arrays): through the value at every breakpoint of any of them (both limits at a step)
    and at ``pieces`` − 1 times evenly between each two neighbouring breakpoints, linear
    between. A nonlinear ``fn`` of linear pieces is not linear; more pieces follow it
    closer."""
    signals = list(signals)
    if not (isinstance(pieces, int) and pieces >= 1):
        raise ValueError(f"pieces = {pieces!r}: give a whole number, at least 1")
    times = np.unique(np.concatenate([np.asarray(g.times, dtype=float) for g in signals]))
    if pieces > 1 and times.size > 1:
        between = times[:-1, None] + np.arange(pieces)[None, :] / pieces * np.diff(times)[:, None]
        times = np.append(between.ravel(), times[-1])
    left = fn(*(_left_limits(g, times) for g in signals))
    right = fn(*(g(times) for g in signals))
    step = left != right
    pts_t = np.repeat(times, np.where(step, 2, 1))
    pts_v = np.column_stack([left, right])[np.column_stack([step, np.ones_like(step)])]
    return Signal(tuple(pts_t.tolist()), tuple(pts_v.tolist()))


def _left_limits(sig: Signal, t: np.ndarray) -> np.ndarray:
    """Values just before times ``t``: the first value of a step, else the value itself."""
    times = np.asarray(sig.times)
    values = np.asarray(sig.values)
    j = np.searchsorted(times, t, side="left")  # first breakpoint at or after t
    hi = np.minimum(j, len(times) - 1)
    lo = np.maximum(j - 1, 0)
    t0, t1 = times[lo], times[hi]
    span = np.where(t1 > t0, t1 - t0, 1.0)
    inner = values[lo] + (t - t0) / span * (values[hi] - values[lo])
    out = np.where(t == t1, values[hi], inner)
    return np.where(j == 0, values[0], np.where(j >= len(times), values[-1], out))


def active_spans(t, active) -> list[tuple[float, float]]:
    """The spans [(start, end), ...] of sample times ``t`` over which ``active`` holds;
    a span still open at the last sample ends there."""
    t = np.asarray(t, dtype=float)
    flags = np.concatenate([[False], np.asarray(active, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(flags.astype(np.int8)))
    starts, ends = edges[::2], edges[1::2]
    return [(float(t[a]), float(t[min(b, t.size - 1)])) for a, b in zip(starts, ends)]


def constant(value: float) -> Signal:
    return Signal((0.0,), (float(value),))


def step(at: float, before: float, after: float) -> Signal:
    return Signal((at, at), (float(before), float(after)))


def window(start: float, duration: float, value: float, base: float = 0.0) -> Signal:
    """``base`` except ``value`` during [start, start + duration)."""
    end = start + duration
    return Signal((start, start, end, end), (base, value, value, base))


def ramp(start: float, end: float, before: float, after: float) -> Signal:
    """Linear change from ``before`` at ``start`` to ``after`` at ``end``."""
    if end < start:
        raise ValueError("ramp end must not precede its start")
    return Signal((start, end), (float(before), float(after)))


def points(pairs) -> Signal:
    """From (t, value) pairs; repeat a time to make a step."""
    pairs = [(float(a), float(b)) for a, b in pairs]
    return Signal(tuple(a for a, _ in pairs), tuple(b for _, b in pairs))
