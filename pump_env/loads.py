"""Load cycles: the loading-valve opening and shaft-speed profiles of an episode.

Each generator returns scenario fields (``load_opening`` and ``speed`` signal specs, see
:mod:`pump_env.scenarios.schema`) drawn from a ``numpy.random.Generator``. Families group
them so that a benchmark split can hold one family out:

* ``basic``: ``constant``, ``steps``, ``ramp``;
* ``paper``: ``paper-dynamic-test`` (full flow -> closure -> full flow), ``sweep-and-pulse``;
* ``flight``: a stochastic helicopter mission — ground run, hover, cruise and manoeuvre
  phases, actuator flow-demand pulses whose rate and size depend on the phase, gust bursts,
  and rotor speed held by the governor within about 2 % of 4600 rpm.
"""

from __future__ import annotations

import numpy as np

from dynamics.blocks.shaft import RATED_SPEED

FAMILIES = {"basic": ("constant", "steps", "ramp"),
            "paper": ("paper-dynamic-test", "sweep-and-pulse"),
            "flight": ("flight",)}
CYCLES = tuple(c for cs in FAMILIES.values() for c in cs)

#: Flight phases: (mean duration [s], base opening, pulse rate [1/s], pulse size range).
PHASES = {
    "ground": (15.0, 0.05, 0.1, (0.05, 0.15)),
    "hover": (20.0, 0.30, 0.8, (0.10, 0.40)),
    "cruise": (30.0, 0.20, 0.3, (0.05, 0.25)),
    "manoeuvre": (10.0, 0.40, 2.0, (0.20, 0.60)),
}
_NEXT = {"ground": ("hover",), "hover": ("cruise", "manoeuvre"), "cruise": ("hover", "manoeuvre"),
         "manoeuvre": ("hover", "cruise")}


def _constant_speed():
    return {"kind": "constant", "value": RATED_SPEED}


def _points(pts):
    return {"kind": "piecewise", "points": [[float(t), float(v)] for t, v in pts]}


def governor_speed(rng: np.random.Generator, duration: float) -> dict:
    """Rotor speed held by the governor: a bounded random walk within +/-2 % of rated."""
    times = np.arange(0.0, duration + 1.0, 1.0)
    dev = np.clip(np.cumsum(rng.normal(0.0, 0.003, times.size)), -0.02, 0.02)
    return _points(zip(times, RATED_SPEED * (1.0 + dev)))


def flight(rng: np.random.Generator, duration: float) -> tuple[dict, dict]:
    """A stochastic mission profile over ``duration`` [s]."""
    pts, t, phase = [(0.0, PHASES["ground"][1])], 0.0, "ground"
    while t < duration:
        mean, base, rate, (lo, hi) = PHASES[phase]
        end = min(duration, t + rng.exponential(mean) + 2.0)
        pts.append((t, base))
        tp = t + rng.exponential(1.0 / rate)
        while tp < end - 0.5:
            width = rng.uniform(0.1, 1.0)
            size = rng.uniform(lo, hi)
            burst = rng.random() < 0.15  # gust burst: three short pulses
            for k in range(3 if burst else 1):
                a = tp + k * 0.25
                b = min(a + (0.1 if burst else width), end - 0.1)
                if b <= a:
                    break
                level = min(1.0, base + size)
                pts += [(a, base), (a + 0.02, level), (b, level), (b + 0.02, base)]
            tp = pts[-1][0] + rng.exponential(1.0 / rate)
        pts.append((end, base))
        t = end
        phase = _NEXT[phase][rng.integers(len(_NEXT[phase]))]
    pts = _monotone(pts)
    return _points(pts), governor_speed(rng, duration)


def _monotone(pts):
    out = []
    for t, v in pts:
        if out and t < out[-1][0]:
            t = out[-1][0]
        if out and t == out[-1][0] and len(out) > 1 and out[-2][0] == t:
            out[-1] = (t, v)
            continue
        out.append((t, v))
    return out


def cycle(name: str, rng: np.random.Generator, duration: float) -> tuple[dict, dict]:
    """(load_opening, speed) scenario fields of load cycle ``name``."""
    if name == "constant":
        return {"kind": "constant", "value": float(rng.uniform(0.2, 1.0))}, _constant_speed()
    if name == "steps":
        n = int(rng.integers(2, 6))
        times = np.unique(np.round(rng.uniform(0.1 * duration, 0.9 * duration, n), 3))
        return ({"kind": "steps", "initial": float(rng.uniform(0.2, 1.0)),
                 "steps": [[float(t), float(rng.uniform(0.0, 1.0))] for t in times]},
                _constant_speed())
    if name == "ramp":
        a, b = sorted(rng.uniform(0.1 * duration, 0.9 * duration, 2))
        return ({"kind": "ramp", "start": float(a), "end": float(b),
                 "before": float(rng.uniform(0.2, 1.0)), "after": float(rng.uniform(0.0, 1.0))},
                _constant_speed())
    if name == "paper-dynamic-test":
        close = float(rng.uniform(0.2, 0.5) * duration)
        reopen = float(close + rng.uniform(0.2, 0.4) * duration)
        return {"kind": "steps", "initial": 1.0, "steps": [[close, 0.0], [reopen, 1.0]]}, _constant_speed()
    if name == "sweep-and-pulse":
        return ({"kind": "sweep-and-pulse", "start": 0.05 * duration, "sweep_time": 0.9 * duration,
                 "pulse_period": 2.0, "pulse_width": 0.25, "pulse_start": 0.5,
                 "pulse_end": duration}, _constant_speed())
    if name == "flight":
        return flight(rng, duration)
    raise ValueError(f"unknown load cycle {name!r}; cycles: {', '.join(CYCLES)}")
