"""Sensor faults: bias, drift, stuck value and dropout, applied to a sampled reading.

These act on what a sensor reports, never on the pump. The sensor models of
``pump_env`` apply them after noise and quantisation; here they are plain functions of a
sampled reading so they can be tested on their own.
"""

from __future__ import annotations

import numpy as np

from .schedules import FaultEvent


def apply_sensor_fault(t: np.ndarray, reading: np.ndarray, event: FaultEvent) -> np.ndarray:
    """The ``reading`` sampled at ``t`` as the faulty sensor reports it (a new array)."""
    out = np.array(reading, dtype=np.float64, copy=True)
    t = np.asarray(t, dtype=np.float64)
    for a, b in event.intervals():
        on = (t >= a) & (t < b)
        if not on.any():
            continue
        if event.kind == "sensor-bias":
            out[on] += event.magnitude
        elif event.kind == "sensor-drift":
            out[on] += event.magnitude * (t[on] - a)
        elif event.kind == "sensor-stuck":
            out[on] = out[np.flatnonzero(on)[0]]
        elif event.kind == "sensor-dropout":
            out[on] = np.nan
        else:
            raise ValueError(f"{event.kind!r} is not a sensor fault")
    return out
