"""The reference detector (benchmark v3): residuals from the pump model itself, with the
nuisances it depends on estimated from the sensors instead of known.

The twin oracle (:mod:`pump_env.benchmark.visibility`) knows each episode's load, speed
and oil temperature exactly, so it bounds detection from above but is no detector. This
one is: its healthy reference is the pump model's own steady state
(:func:`dynamics.equilibrium.steady_states`, nothing fitted to data), tabulated once over
loading-valve openings, oil temperatures and shaft speeds (:class:`ModelReference`). At
each window

* the oil temperature probe and the speed pickup give the temperature and speed, and the
  table is interpolated between its grid lines there;
* the unmeasured load is estimated from the outlet pressure: on each slice of the table
  the steady outlet pressure rises monotonically as the valve closes (by the droop on
  the regulated plateau, steeply where the swash is on its stop), so the measured
  pressure names the opening;
* the residuals are the measured case drain and case pressure minus the model's at that
  estimate, and the outlet pressure's excess over the model's dead-head pressure (which
  no healthy steady state exceeds: a blocked compensator edge or a stuck spool does).

This is the analytical-redundancy reading of the bond graph's steady state, the route the
seed paper proposes for bond-graph fault detection. Its residuals feed the CUSUM of
:class:`agents.detectors.CusumDetector` over quasi-steady windows, and its threshold is
calibrated on ``val`` (:data:`THRESHOLD`, ``benchmarks/reference_calibration.py``), never
on a test split: an honest ceiling for detectors of these sensors, below the oracle's.
"""

from __future__ import annotations

import functools

import numpy as np

from pump_env.envs import task_of
from pump_env.sensors import CHANNELS

from ._args import number_arg
from .detectors import CusumDetector
from .healthy_map import P_CASE, P_OUT, Q_CASE, SPEED, TEMP

#: The table's loading-valve openings, oil temperatures [°C] and speeds (x rated).
OPENINGS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.85, 1.0)
TEMPERATURES = tuple(float(t) for t in range(-40, 125, 5))
SPEEDS = (0.98, 1.0, 1.02)
#: Residual scale [x nominal] of each channel: case drain, case pressure, outlet pressure.
SIGMA = (0.02, 0.02, 0.005)
#: Quasi-steady case: its pressure's half-window means differ by less than this [x nominal]
#: (10 times their noise), for this many windows in a row (chosen on val draws).
CASE_DRIFT = 0.006
SETTLE_WINDOWS = 3
#: The oil temperature probe's nominal value [°C]: its reading is scaled by it.
TEMP_NOMINAL = CHANNELS["oil_temperature"].nominal
#: CUSUM drift and threshold (in units of SIGMA); the threshold calibrated on val
#: (``benchmarks/reference_calibration.py``: the lowest level of the val curve within 0.1
#: false alarms per flight hour; ``benchmarks/results/reference-calibration.json``).
DRIFT = 1.5
THRESHOLD = 416.21266451373936


class ModelReference:
    """The healthy pump's steady outlet pressure, case drain and case pressure [x nominal]
    over :data:`OPENINGS` x :data:`TEMPERATURES` x :data:`SPEEDS`, and their reading at a
    window's measured outlet pressure, speed and temperature."""

    def __init__(self):
        # (speeds, temperatures, openings from closed to open, 3): p_out, q_case, p_case;
        # read with the openings reversed, so that each slice's outlet pressure ascends
        # (it falls as the valve opens) as np.interp needs, without sorting every window
        self.table = _table()
        self._ascending = self.table[:, :, ::-1]

    def expected(self, p_out: np.ndarray, speed: np.ndarray, temp: np.ndarray):
        """Per window: the model's case drain and case pressure at the opening the outlet
        pressure names, and the model's dead-head outlet pressure [x nominal]."""
        s = np.interp(speed, SPEEDS, np.arange(len(SPEEDS)))
        k = np.interp(temp, TEMPERATURES, np.arange(len(TEMPERATURES)))
        out = np.empty((p_out.size, 3))
        for i in range(p_out.size):
            corner = _bilinear(self._ascending, s[i], k[i])  # (openings, 3), p_out ascending
            p = corner[:, 0]
            out[i, 0] = np.interp(p_out[i], p, corner[:, 1])
            out[i, 1] = np.interp(p_out[i], p, corner[:, 2])
            out[i, 2] = p[-1]
        return out[:, 0], out[:, 1], out[:, 2]


def _bilinear(table: np.ndarray, s: float, k: float) -> np.ndarray:
    """``table`` (speeds, temperatures, ...) read between grid lines at fractional indices."""
    s0, k0 = min(int(s), table.shape[0] - 2), min(int(k), table.shape[1] - 2)
    ds, dk = s - s0, k - k0
    return ((1 - ds) * ((1 - dk) * table[s0, k0] + dk * table[s0, k0 + 1])
            + ds * ((1 - dk) * table[s0 + 1, k0] + dk * table[s0 + 1, k0 + 1]))


@functools.lru_cache(maxsize=1)
def _table() -> np.ndarray:
    """The steady states of the default pump over the grid (computed once per process)."""
    from dynamics import signals as sg
    from dynamics.compiled import tolerances
    from dynamics.equilibrium import steady_states
    from dynamics.layout import G, N_SIGNALS, RATED_SPEED, parameter_vector
    from dynamics.model import evaluate
    from dynamics.simulator import Case

    grid = [(v, t, o) for v in SPEEDS for t in TEMPERATURES for o in OPENINGS]
    inputs = []
    for v, t, o in grid:
        case = Case(duration=1.0, inputs={"load_circuit.opening": sg.constant(o), "fluid.temperature": sg.constant(t),
                                          "shaft.speed": sg.constant(v * RATED_SPEED)})
        inputs.append([sig(0.0) for sig in case.channel_signals()])
    u = np.array(inputs)
    p = np.repeat(parameter_vector()[None], len(grid), axis=0)
    y = steady_states(p, u, *tolerances(1e-8))
    nominal = [CHANNELS[c].nominal for c in ("p_out", "q_case", "p_case")]
    out = np.empty((len(grid), 3))
    sig = np.empty(N_SIGNALS)
    for i in range(len(grid)):
        evaluate(y[i], p[i], u[i], np.empty(y.shape[1]), sig)
        out[i] = [sig[G.p_out] / nominal[0], sig[G.q_case] / nominal[1], sig[G.p_case] / nominal[2]]
    return out.reshape(len(SPEEDS), len(TEMPERATURES), len(OPENINGS), 3)


class ReferenceDetector(CusumDetector):
    """``reference`` (Detect): CUSUMs of the model-based residuals of :class:`ModelReference`
    (case drain and case pressure two-sided through their magnitude, the outlet pressure's
    excess over dead head one-sided), each divided by its :data:`SIGMA`, over quasi-steady
    windows; the alarm is up while one exceeds :data:`THRESHOLD` (``reference=T`` sets
    another), or at once for an implausible reading (a sensor fault)."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "2"

    def __init__(self, env_id: str, arg: str | None = None):
        if task_of(env_id) != "detect":
            raise ValueError("the reference detector is a Detect baseline")
        threshold = THRESHOLD if arg is None else number_arg(arg, "reference threshold", "sigma", above=True)
        super().__init__(env_id, sigma=1.0, drift=DRIFT, threshold=threshold, healthy=ModelReference())
        self._settled = None

    def _implausible(self, obs: np.ndarray) -> np.ndarray:
        """Only readings no pump makes (:meth:`ThresholdDetector.implausible`): an outlet
        pressure far off nominal is a load the model explains (a cold closure spike)."""
        return self.sensor_check.implausible(obs)

    def _steady(self, obs: np.ndarray, inside: np.ndarray, starts: np.ndarray) -> np.ndarray:
        """Quasi-steady as :class:`CusumDetector` has it, and the case settled too: the case
        pressure's two half-window means within :data:`CASE_DRIFT` of each other, for
        :data:`SETTLE_WINDOWS` windows in a row (in cold oil the case drains slowly after a
        load change, long after the outlet pressure has settled)."""
        half = obs.shape[1] // 2
        case = np.abs(obs[:, half:, P_CASE].mean(axis=1) - obs[:, :half, P_CASE].mean(axis=1)) < CASE_DRIFT
        now = super()._steady(obs, inside, starts) & case
        if self._settled is None or self._settled.size != now.size:
            self._settled = np.zeros(now.size, dtype=np.int64)
        self._settled = np.where(now, np.where(starts, 0, self._settled) + 1, 0)
        return self._settled >= SETTLE_WINDOWS

    def _residuals(self, mean: np.ndarray):
        if mean.shape[1] <= TEMP:
            raise ValueError("the reference detector needs the suites' five channels (oil temperature last)")
        q, pc, dead = self.healthy.expected(mean[:, P_OUT], mean[:, SPEED], mean[:, TEMP] * TEMP_NOMINAL)
        r = np.stack([np.abs(mean[:, Q_CASE] - q) / SIGMA[0], np.abs(mean[:, P_CASE] - pc) / SIGMA[1],
                      np.maximum(0.0, mean[:, P_OUT] - dead) / SIGMA[2]], axis=1)
        return r, np.ones(mean.shape[0], dtype=bool)
