"""Load cycles: the loading-valve opening and shaft-speed profiles of an episode.

Each generator returns scenario fields (``load_opening`` and ``speed`` signal specs, see
:mod:`pump_env.scenarios.schema`) drawn from a ``numpy.random.Generator``. Families group
them so that a benchmark split can hold one family out:

* ``basic``: ``constant``, ``steps``, ``ramp`` (openings 0.02 .. 1, low ones included);
* ``paper``: ``paper-dynamic-test`` (full flow -> closure -> full flow), ``sweep-and-pulse``;
* ``flight``: a stochastic transport mission — ground run, hover, cruise and manoeuvre
  phases, actuator flow-demand pulses whose rate and size depend on the phase, gust bursts;
* ``utility``: a stochastic utility mission (sling-load and winch work) on the same
  envelope — openings, pulse sizes and rates inside those of ``flight`` — but another
  phase structure: long hovers with repeated load pickups, slow demand ramps instead of
  steps, short transits. Held out of training by the benchmark, it tests a load
  *profile* the detector has not seen, not a new operating range.

In every family the rotor speed is held by the governor, wandering about 4600 rpm within
2 % (:func:`governor_speed`), so no family is told apart by its speed alone.
"""

from __future__ import annotations

import numpy as np

from dynamics.blocks.shaft import RATED_SPEED

FAMILIES = {"basic": ("constant", "steps", "ramp"),
            "paper": ("paper-dynamic-test", "sweep-and-pulse"),
            "flight": ("flight",),
            "utility": ("utility",)}
CYCLES = tuple(c for cs in FAMILIES.values() for c in cs)
#: The families that are whole missions (an engine start, a warm-up, then flight).
MISSIONS = ("flight", "utility")

#: Flight phases: (mean duration [s], base opening, pulse rate [1/s], pulse size range).
PHASES = {
    "ground": (15.0, 0.05, 0.1, (0.05, 0.15)),
    "hover": (20.0, 0.30, 0.8, (0.10, 0.40)),
    "cruise": (30.0, 0.20, 0.3, (0.05, 0.25)),
    "manoeuvre": (10.0, 0.40, 2.0, (0.20, 0.60)),
}
_NEXT = {"ground": ("hover",), "hover": ("cruise", "manoeuvre"), "cruise": ("hover", "manoeuvre"),
         "manoeuvre": ("hover", "cruise")}
#: Utility mission phases, as :data:`PHASES` (rates and sizes inside the flight ranges).
UTILITY_PHASES = {
    "ground": (10.0, 0.05, 0.1, (0.05, 0.15)),
    "pickup": (40.0, 0.35, 1.2, (0.15, 0.45)),
    "transit": (12.0, 0.20, 0.3, (0.05, 0.20)),
}
_UTILITY_NEXT = {"ground": ("pickup",), "pickup": ("transit", "pickup"), "transit": ("pickup",)}


def _points(pts):
    return {"kind": "piecewise", "points": [[float(t), float(v)] for t, v in pts]}


#: Governor speed error: correlation time [s], standard deviation and band [fraction of rated].
GOVERNOR_TIME = 10.0
GOVERNOR_SPREAD = 0.007
GOVERNOR_BAND = 0.02


def governor_speed(rng: np.random.Generator, duration: float) -> dict:
    """Rotor speed held by the governor, a point a second [rad/s]. The governor's integral
    action returns the speed to rated, so what is left is a first-order Gauss-Markov
    (Ornstein-Uhlenbeck) wander of the error: correlation time :data:`GOVERNOR_TIME`,
    standard deviation :data:`GOVERNOR_SPREAD` (guesses), kept inside the +/-2 % band. A
    random walk clipped to the band would instead park at its edges over a long flight."""
    times = np.arange(0.0, duration + 1.0, 1.0)
    noise = rng.normal(0.0, 1.0, times.size)
    keep = np.exp(-1.0 / GOVERNOR_TIME)
    dev = np.empty(times.size)
    dev[0] = GOVERNOR_SPREAD * noise[0]  # from the stationary distribution
    for k in range(1, times.size):
        dev[k] = keep * dev[k - 1] + GOVERNOR_SPREAD * np.sqrt(1.0 - keep * keep) * noise[k]
    dev = np.clip(dev, -GOVERNOR_BAND, GOVERNOR_BAND)
    return _points(zip(times, RATED_SPEED * (1.0 + dev)))


def flight(rng: np.random.Generator, duration: float, mission: str = "transport") -> tuple[dict, dict]:
    """A stochastic mission profile over ``duration`` [s]: ``"transport"`` (the ``flight``
    family: step-like demand pulses) or ``"utility"`` (ramped pulses, see the module)."""
    phases, chain = (PHASES, _NEXT) if mission == "transport" else (UTILITY_PHASES, _UTILITY_NEXT)
    edge = (0.02, 0.02) if mission == "transport" else (0.05, 0.3)  # pulse rise time range [s]
    pts, t, phase = [(0.0, phases["ground"][1])], 0.0, "ground"
    while t < duration:
        mean, base, rate, (lo, hi) = phases[phase]
        end = min(duration, t + rng.exponential(mean) + 2.0)
        pts.append((t, base))
        tp = t + rng.exponential(1.0 / rate)
        while tp < end - 0.5:
            width = rng.uniform(0.1, 1.0)
            size = rng.uniform(lo, hi)
            burst = rng.random() < 0.15  # gust burst: three short pulses
            rise = float(rng.uniform(*edge))
            for k in range(3 if burst else 1):
                a = tp + k * 0.25
                b = min(a + (0.1 if burst else width), end - 0.1)
                if b <= a:
                    break
                level = min(1.0, base + size)
                pts += [(a, base), (a + rise, level), (b, level), (b + rise, base)]
            tp = pts[-1][0] + rng.exponential(1.0 / rate)
        pts.append((end, base))
        t = end
        phase = chain[phase][rng.integers(len(chain[phase]))]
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


def _opening(name: str, rng: np.random.Generator, duration: float) -> dict:
    """The ``load_opening`` field of a non-mission cycle."""
    if name == "constant":
        return {"kind": "constant", "value": float(rng.uniform(0.02, 1.0))}
    if name == "steps":
        n = int(rng.integers(2, 6))
        times = np.unique(np.round(rng.uniform(0.1 * duration, 0.9 * duration, n), 3))
        return {"kind": "steps", "initial": float(rng.uniform(0.02, 1.0)),
                "steps": [[float(t), float(rng.uniform(0.0, 1.0))] for t in times]}
    if name == "ramp":
        a, b = sorted(rng.uniform(0.1 * duration, 0.9 * duration, 2))
        return {"kind": "ramp", "start": float(a), "end": float(b),
                "before": float(rng.uniform(0.02, 1.0)), "after": float(rng.uniform(0.0, 1.0))}
    if name == "paper-dynamic-test":
        close = float(rng.uniform(0.2, 0.5) * duration)
        reopen = float(close + rng.uniform(0.2, 0.4) * duration)
        return {"kind": "steps", "initial": 1.0, "steps": [[close, 0.0], [reopen, 1.0]]}
    if name == "sweep-and-pulse":
        return {"kind": "sweep-and-pulse", "start": 0.05 * duration, "sweep_time": 0.9 * duration,
                "pulse_period": 2.0, "pulse_width": 0.25, "pulse_start": 0.5, "pulse_end": duration}
    raise ValueError(f"unknown load cycle {name!r}; cycles: {', '.join(CYCLES)}")


def cycle(name: str, rng: np.random.Generator, duration: float) -> tuple[dict, dict]:
    """(load_opening, speed) scenario fields of load cycle ``name``."""
    if name == "flight":
        return flight(rng, duration)
    if name == "utility":
        return flight(rng, duration, mission="utility")
    return _opening(name, rng, duration), governor_speed(rng, duration)


def transients(opening: dict, duration: float, size: float = 0.05) -> np.ndarray:
    """Times [s] at which the ``opening`` signal spec starts a change of at least ``size``
    (a step, the start of a ramp, a pulse edge), sorted, within [0, ``duration``)."""
    kind = opening["kind"]
    if kind == "constant":
        times = []
    elif kind == "steps":
        levels = [opening["initial"]] + [v for _, v in opening["steps"]]
        times = [t for (t, _), a, b in zip(opening["steps"], levels[:-1], levels[1:]) if abs(b - a) >= size]
    elif kind == "ramp":
        times = [opening["start"]] if abs(opening["after"] - opening["before"]) >= size else []
    elif kind == "piecewise":
        pts = opening["points"]
        times = [t0 for (t0, v0), (_, v1) in zip(pts[:-1], pts[1:]) if abs(v1 - v0) >= size]
    elif kind == "sweep-and-pulse":
        starts = np.arange(opening["pulse_start"], opening["pulse_end"], opening["pulse_period"])
        times = list(starts) + list(starts + opening["pulse_width"])
    else:
        raise ValueError(f"transients: unknown opening kind {kind!r}")
    times = np.unique(np.asarray(times, dtype=np.float64))
    return times[(times >= 0.0) & (times < duration)]
