"""Which fault events any detector could see: a ceiling for Detect's detection rate.

Some fault events leave no trace in the readings: a jam that catches the spool while the
load holds still changes nothing until the load moves, and a small erosion moves the
outlet pressure by a fraction of the transducer's noise. A detection-rate aim is only
meaningful against the events that can be seen at all. This module measures that, with
an oracle far stronger than any agent:

* it knows each episode's healthy twin exactly: the same scenario (load, speed, oil
  temperature) simulated without its physical faults, noise-free;
* the residual of a channel is the faulty pump's noise-free signal minus the twin's, plus
  the sensor fault's own effect (bias, drift) on that channel's reading;
* the sensor noise is white and Gaussian with the channel's documented rms σ
  (:data:`pump_env.sensors.CHANNELS`), so the mean residual over the last n samples of
  the output grid has standard deviation σ/√n under no fault;
* an event is **visible** at the first sample inside its detection window (Detect-v2's:
  [start, min(start + 5 s, end + 1 s))) where, for some channel and some n of
  :data:`SCALES`, the mean residual over the last n samples exceeds :data:`Z`·σ/√n. A
  stuck or dropped-out sensor is visible at its first faulty sample (the noise vanishes,
  or the reading is 0).

:data:`Z` = 6 bounds this oracle's own false alarms: testing every sample of every
channel at every scale, the two-sided Gaussian tail beyond 6σ (about 2e-9) gives at most
about 0.1 false alarms per flight hour even if every test were independent
(3.6e6 samples/h x 3 scales x 5 channels x 2e-9). A share of visible events is therefore
an upper bound on what a detector of these sensors can reach at Detect's false-alarm aim.
"""

from __future__ import annotations

import numpy as np

from dynamics.simulator import simulate_batch
from faults import PHYSICAL, apply_sensor_fault

from ..envs.tasks import GRACE, MAX_DELAY
from ..scenarios import from_dict
from ..sensors import CHANNELS

#: Threshold of the oracle's test, in standard deviations of the window mean.
Z = 6.0
#: Window lengths the oracle averages over [output samples]: 10 ms, 0.1 s and 1 s at 1 kHz.
SCALES = (10, 100, 1000)


def _first_crossing(residual: np.ndarray, sigma: float, lo: int, hi: int) -> int | None:
    """The first sample index k in [lo, hi) where the mean of ``residual`` over the last n
    samples (n of :data:`SCALES`, fewer at the start of the run) exceeds Z·σ/√n."""
    csum = np.concatenate([[0.0], np.cumsum(residual)])
    best = None
    for n in SCALES:
        k = np.arange(lo, hi)
        first = np.maximum(k + 1 - n, 0)
        count = k + 1 - first
        mean = (csum[k + 1] - csum[first]) / count
        over = np.flatnonzero(np.abs(mean) > Z * sigma / np.sqrt(count))
        if over.size and (best is None or k[over[0]] < best):
            best = int(k[over[0]])
    return best


def event_visibility(records: list[dict], channels) -> list[list[dict]]:
    """Per scenario record (one batch: records must share duration and output rate), per
    fault interval: ``kind``, ``start`` [s], ``scored`` (its window closes within the
    episode, as Detect scores it), ``visible`` (bool) and ``delay`` [s] from its start to
    the first visible sample (NaN if never), as the module docstring defines them."""
    faulty = [i for i, r in enumerate(records) if r["faults"]]  # healthy episodes have no events
    twins = [from_dict({**records[i], "faults": []}).case() for i in faulty]
    physical = [from_dict({**records[i], "faults": [f for f in records[i]["faults"] if f["kind"] in PHYSICAL]}).case()
                for i in faulty]
    runs = simulate_batch(twins + physical)
    out = [[] for _ in records]
    for j, i in enumerate(faulty):
        record, twin, bad = records[i], runs[j], runs[len(faulty) + j]
        if not (twin.ok and bad.ok):
            raise RuntimeError(f"scenario {record.get('name')!r}: the simulation failed "
                               f"({twin.status}, {bad.status})")
        scenario = from_dict(record)
        t = twin.t
        residual = {c: bad[CHANNELS[c].signal] - twin[CHANNELS[c].signal] for c in channels}
        at_once = []  # (start, end) of stuck or dropped-out readings
        for ev in scenario.fault_events():
            if ev.physical or ev.sensor not in residual:
                continue
            if ev.kind in ("sensor-stuck", "sensor-dropout"):
                at_once += ev.intervals()
            else:
                residual[ev.sensor] = residual[ev.sensor] + apply_sensor_fault(t, np.zeros_like(t), ev)
        rows = []
        for ev in scenario.fault_events():
            for a, b in ev.intervals():
                close = min(a + MAX_DELAY, b + GRACE)
                lo = int(np.searchsorted(t, a, side="left"))
                hi = int(np.searchsorted(t, min(close, scenario.duration), side="left"))
                hits = [_first_crossing(residual[c], CHANNELS[c].noise, lo, hi) for c in channels]
                if any(s <= a < e for s, e in at_once):
                    hits.append(lo)
                hits = [k for k in hits if k is not None and k < hi]
                first = min(hits, default=None)
                rows.append({"kind": ev.kind, "start": a, "scored": bool(close <= scenario.duration),
                             "visible": first is not None,
                             "delay": float(t[first] - a) if first is not None else float("nan")})
        out[i] = rows
    return out


__all__ = ["Z", "SCALES", "event_visibility"]
