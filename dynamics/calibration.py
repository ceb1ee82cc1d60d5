"""Calibration of the defaults that close the model on the rated point.

The seed paper gives the rated point (section 3.2.2): 4600 rpm, 160 bar, 27.17 L/min
delivered, 0.63 L/min case drain. Three defaults are not measured but set so the model
meets it at steady state, with every other default fixed:

* ``compensator.spring.preload`` -> 160 bar discharge pressure at the rated opening;
* ``leakage.valve_plate.film`` -> 0.63 L/min case drain;
* ``case.drain.filter.permeance`` -> 2 bar case pressure at the rated case drain.

Run ``python -m dynamics.calibration`` to recompute them after changing another default,
and copy the printed values into the blocks' parameter tables.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import fsolve

from .compiled import tolerances
from .equilibrium import steady_states
from .layout import G, INPUT_NAMES, INPUT_SPECS, N_SIGNALS, PARAMETER_NAMES, S, default_parameters
from .model import evaluate
from .simulator import Case

RATED_PRESSURE = 160.0e5  # Pa
RATED_CASE_DRAIN = 0.63e-3 / 60.0  # m^3/s
RATED_CASE_PRESSURE = 2.0e5  # Pa
CALIBRATED = ("compensator.spring.preload", "leakage.valve_plate.film", "case.drain.filter.permeance")


def rated_steady_state(params: np.ndarray) -> np.ndarray:
    """Steady state (S,) at rated speed and opening 1 for parameter vector ``params``."""
    u0 = np.array([[Case(duration=1.0).channel_signals()[c](0.0) for c in range(len(INPUT_NAMES))]])
    rtol, atol = tolerances(1e-8)
    return steady_states(params[None, :], u0, rtol, atol)[0]


def _case_drain(y: np.ndarray, params: np.ndarray) -> float:
    u0 = np.array([Case(duration=1.0).channel_signals()[c](0.0) for c in range(len(INPUT_NAMES))])
    sig = np.empty(N_SIGNALS)
    evaluate(y, params, u0, np.empty(y.size), sig)
    return sig[G.q_case]


def calibrate() -> dict[str, float]:
    """Solve for the three calibrated defaults; returns name -> SI value."""
    base = default_parameters()
    idx = [PARAMETER_NAMES.index(n) for n in CALIBRATED]
    x0 = base[idx].copy()

    def residual(z):
        p = base.copy()
        p[idx] = x0 * z
        y = rated_steady_state(p)
        return [y[S.outlet_pressure] / RATED_PRESSURE - 1.0,
                _case_drain(y, p) / RATED_CASE_DRAIN - 1.0,
                y[S.case_pressure] / RATED_CASE_PRESSURE - 1.0]

    z = fsolve(residual, np.ones(3), xtol=1e-12)
    return {n: float(v) for n, v in zip(CALIBRATED, x0 * z)}


if __name__ == "__main__":
    assert INPUT_SPECS  # inputs at their rated defaults
    for name, value in calibrate().items():
        print(f"{name} = {value:.6g}")
