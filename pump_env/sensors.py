"""Sensor models: what a monitoring system reads from the pump.

A :class:`SensorSuite` samples chosen simulator signals at the simulation output rate,
adds Gaussian noise, quantises, applies the scenario's sensor faults and scales each
channel by a documented nominal value. :func:`decimate` then brings the readings to the
sensor sample rate through a boxcar anti-alias filter (the mean of each block of samples:
a moving-average FIR whose first zero sits at the new sample rate). A dropped-out reading (sensor-dropout)
reads 0, like a dead transducer. Scaled readings are clipped to ``[-bound, bound]``.

Default channels are those a helicopter health-monitoring system can have: outlet
pressure, case drain pressure, case drain flow, shaft speed. Laboratory channels (swash
angle, spool position, control pressure) and the oil temperature probe are opt-in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from dynamics.layout import SIGNAL_NAMES
from faults import FaultEvent, apply_sensor_fault

from ._batch import SERIAL_MAX


@dataclass(frozen=True)
class Channel:
    """One sensor: the signal it reads, its nominal value and noise/quantum (SI)."""

    name: str
    signal: str
    nominal: float
    noise: float
    quantum: float
    description: str


CHANNELS = {c.name: c for c in (
    Channel("p_out", "p_out", 160e5, 0.2e5, 0.01e5, "outlet pressure transducer, 0.2 bar rms noise"),
    Channel("p_case", "p_case", 2e5, 0.02e5, 0.001e5, "case drain pressure, 0.02 bar rms noise"),
    Channel("q_case", "q_case", 0.63e-3 / 60, 0.005e-3 / 60, 0.001e-3 / 60,
            "case drain flow meter, 0.005 L/min rms noise"),
    Channel("speed", "speed", 481.7, 0.5, 0.01, "shaft speed pickup, 0.5 rad/s rms noise"),
    Channel("swash_angle", "swash_angle", 0.27, 1e-3, 1e-5, "laboratory: swash angle"),
    Channel("x_spool", "x_spool", 3e-4, 1e-6, 1e-8, "laboratory: compensator spool position"),
    Channel("p_control", "p_control", 100e5, 0.2e5, 0.01e5, "laboratory: control pressure"),
    Channel("oil_temperature", "oil_temperature", 60.0, 0.2, 0.1,
            "opt-in: hydraulic fluid temperature probe [degC], 0.2 degC rms noise"),
)}
DEFAULT_CHANNELS = ("p_out", "p_case", "q_case", "speed")
#: What the monitoring envs (Detect-v3, Diagnose-v3) and the monitoring suites read by
#: default: the four above and the oil temperature probe, so a model can learn how
#: temperature moves the case drain.
MONITOR_CHANNELS = DEFAULT_CHANNELS + ("oil_temperature",)


def decimate(window: np.ndarray, factor: int) -> np.ndarray:
    """Block means of ``factor`` samples along axis 1 of (N, M, C) readings (M % factor == 0)."""
    if factor == 1:
        return window
    n, m, c = window.shape
    if m % factor:
        raise ValueError(f"{m} samples do not split into blocks of {factor}")
    return window.reshape(n, m // factor, factor, c).mean(axis=2, dtype=np.float64).astype(window.dtype)


class SensorSuite:
    """Reads (M, G) simulator signals into (M, C) scaled observations."""

    def __init__(self, channels=DEFAULT_CHANNELS, bound: float = 20.0):
        unknown = [c for c in channels if c not in CHANNELS]
        if unknown:
            raise ValueError(f"unknown sensor channel(s) {unknown}; available: {', '.join(CHANNELS)}")
        if not bound > 0:
            raise ValueError("bound must be > 0")
        self.channels = tuple(CHANNELS[c] for c in channels)
        self.index = np.array([SIGNAL_NAMES.index(c.signal) for c in self.channels])
        self.nominal = np.array([c.nominal for c in self.channels])
        self.noise = np.array([c.noise for c in self.channels])
        self.quantum = np.array([c.quantum for c in self.channels])
        self.bound = float(bound)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    def read(self, t: np.ndarray, signals: np.ndarray, noise: np.ndarray,
             sensor_faults: list[list[FaultEvent]], frozen: list[dict], physical: bool = False,
             first_row: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Readings of N runs at sample times ``t`` (N, M) from simulator signals (N, ≥ M +
        ``first_row``, G; rows ``first_row`` on are read, non-finite values as 0) and
        standard-normal ``noise`` (N, M, C): returns (N, M, C) float32 readings (scaled,
        or SI with ``physical``) and the number of clipped values per run (N,).

        ``sensor_faults[i]`` are run i's sensor faults; ``frozen[i]`` carries, between
        successive windows of one episode, the values its stuck sensors froze at (start
        each episode with ``{}``). The noise and quantisation, then the scaling and
        clipping, are each one compiled pass; only runs with sensor faults touch Python.
        """
        n, m, c = noise.shape
        raw = np.empty((n, m, c))
        quantised_readings(signals, first_row, self.index, noise, self.noise, self.quantum, raw)
        for i, events in enumerate(sensor_faults):
            for k, ev in enumerate(events):
                if ev.sensor in self.names:
                    self._apply(t[i], raw[i], k, ev, frozen[i])
        out = np.empty((n, m, c), dtype=np.float32)
        clipped = np.empty(n, dtype=np.int64)
        scaled_readings(raw, self.nominal, self.bound, physical, out, clipped)
        return out, clipped

    def _apply(self, t, raw, k, ev, frozen) -> None:
        j = self.names.index(ev.sensor)
        if ev.kind != "sensor-stuck":
            raw[:, j] = apply_sensor_fault(t, raw[:, j], ev)
            return
        for a, b in ev.intervals():
            on = (t >= a) & (t < b)
            if on.any():
                frozen.setdefault((k, a), raw[np.flatnonzero(on)[0], j])
                raw[on, j] = frozen[(k, a)]

    def labels(self, physical: bool = False) -> list[str]:
        """Axis labels with units: SI, or the scaled reading as a multiple of its nominal."""
        from dynamics.layout import SIGNAL_SPECS

        out = []
        for c in self.channels:
            unit = SIGNAL_SPECS[c.signal][0]
            out.append(f"{c.name} [{unit}]" if physical else f"{c.name} [x {c.nominal:g} {unit}]")
        return out

    def bounds(self, physical: bool = False) -> tuple[np.ndarray, np.ndarray]:
        hi = self.bound * (self.nominal if physical else np.ones_like(self.nominal))
        return -hi, hi


@njit(cache=True)
def _quantised(signals, first_row, index, noise, sigma, quantum, raw):
    """raw[k, j] = quantised (signal of channel j at row first_row + k, non-finite as 0,
    plus noise x sigma_j): one run's analogue-to-digital readings before faults."""
    for k in range(raw.shape[0]):
        for j in range(raw.shape[1]):
            v = signals[first_row + k, index[j]]
            if not np.isfinite(v):
                v = 0.0
            raw[k, j] = np.round((v + noise[k, j] * sigma[j]) / quantum[j]) * quantum[j]


@njit(cache=True)
def _scaled(raw, nominal, bound, physical, out):
    """One run's readings divided by their nominal values (non-finite, i.e. dropped out,
    as 0), clipped to [-bound, bound], SI again if ``physical``, into float32 ``out``;
    returns how many were clipped."""
    count = 0
    for k in range(raw.shape[0]):
        for j in range(raw.shape[1]):
            v = raw[k, j]
            if not np.isfinite(v):
                v = 0.0
            x = v / nominal[j]
            if abs(x) > bound:
                count += 1
                x = bound if x > 0.0 else -bound
            out[k, j] = x * nominal[j] if physical else x
    return count


@njit(cache=True)
def _quantised_serial(signals, first_row, index, noise, sigma, quantum, raw):
    for i in range(raw.shape[0]):
        _quantised(signals[i], first_row, index, noise[i], sigma, quantum, raw[i])


@njit(cache=True, parallel=True)
def _quantised_parallel(signals, first_row, index, noise, sigma, quantum, raw):
    for i in prange(raw.shape[0]):
        _quantised(signals[i], first_row, index, noise[i], sigma, quantum, raw[i])


@njit(cache=True)
def _scaled_serial(raw, nominal, bound, physical, out, clipped):
    for i in range(raw.shape[0]):
        clipped[i] = _scaled(raw[i], nominal, bound, physical, out[i])


@njit(cache=True, parallel=True)
def _scaled_parallel(raw, nominal, bound, physical, out, clipped):
    for i in prange(raw.shape[0]):
        clipped[i] = _scaled(raw[i], nominal, bound, physical, out[i])


def quantised_readings(signals, first_row, index, noise, sigma, quantum, raw):
    """raw[i] = run i's quantised readings (:func:`_quantised`), runs over threads in a
    batch of more than :data:`SERIAL_MAX`."""
    kernel = _quantised_serial if raw.shape[0] <= SERIAL_MAX else _quantised_parallel
    kernel(signals, first_row, index, noise, sigma, quantum, raw)


def scaled_readings(raw, nominal, bound, physical, out, clipped):
    """out[i] = run i's scaled readings, ``clipped[i]`` their clipped count (:func:`_scaled`),
    runs over threads in a batch of more than :data:`SERIAL_MAX`."""
    kernel = _scaled_serial if raw.shape[0] <= SERIAL_MAX else _scaled_parallel
    kernel(raw, nominal, bound, physical, out, clipped)
