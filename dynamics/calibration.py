"""Calibration of the defaults that close the model on the rated point.

The seed paper gives the rated point (section 3.2.2): 4600 rpm, 160 bar, 27.17 L/min
delivered, 0.63 L/min case drain. Three defaults are not measured but set so the model
meets it at steady state, with every other default fixed:

* ``compensator.spring.preload`` -> 160 bar discharge pressure at the rated opening;
* ``leakage.valve_plate.film`` -> 0.63 L/min case drain;
* ``case.drain.filter.permeance`` -> 2 bar case pressure at the rated case drain.

Run ``python -m dynamics.calibration`` to recompute them after changing another default,
and copy the printed values into the blocks' parameter tables.

:func:`moment_offsets` (``python -m dynamics.calibration --moments``, about a minute) sets
the mean-value bank's effective valve-plate timing offsets from the resolved bank: at
piston fidelity (9 pistons) at dead head and at the rated load, the pistons' mean moment
on the swashplate is what balances the stroking and rate pistons' (the swashplate at rest
on average), and the offsets that give that moment are fitted linearly in tan β. Run it
before the rated-point calibration, which depends on it.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from scipy.optimize import fsolve

from .blocks.rate_piston import moment as rate_moment
from .blocks.stroking_piston import area as stroking_area
from .compiled import tolerances
from .equilibrium import steady_states
from .layout import G, INPUT_NAMES, INPUT_SPECS, N_SIGNALS, PARAMETER_NAMES, PARAMETER_SPECS, S, default_parameters
from .model import evaluate
from .signals import constant
from .simulator import Case, simulate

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


def piston_moment_share(opening: float) -> tuple[float, float]:
    """At piston fidelity, steady at loading-valve ``opening``: (tan β / tan β_max, the
    offsets' sum sin δ₁ + sin δ₂ [1] that the pistons' mean moment implies), from the
    moment balance of the last 0.3 s of 1.5 s (stroking piston against rate piston)."""
    d = {name: spec.default for name, spec in PARAMETER_SPECS.items()}
    run = simulate(Case(duration=1.5, output_rate=50_000.0, pistons=9,
                        inputs={"load_circuit.opening": constant(opening)}))
    late = run.t > 1.2
    beta, p_out = run["swash_angle"][late], run["p_out"][late]
    stroking = np.mean(stroking_area(d["stroking_piston.diameter"]) * d["stroking_piston.lever"]
                       * (run["p_control"][late] - run["p_case"][late]) / np.cos(beta) ** 2)
    rate = np.mean([rate_moment(b, 0.0, math.tan(d["swashplate.max_angle"]), d["rate_piston.preload"],
                                d["rate_piston.stiffness"], d["rate_piston.lever"], 0.0) for b in beta])
    pistons = stroking - rate
    bank = 9 * 0.25 * math.pi * d["piston_bank.piston_diameter"] ** 2 * d["piston_bank.pitch_radius"]
    share = -pistons * 2 * math.pi * np.mean(np.cos(beta) ** 2) / (bank * np.mean(p_out))
    return float(np.tan(beta.mean()) / math.tan(d["swashplate.max_angle"])), float(share)


def moment_offsets() -> dict[str, float]:
    """The mean-value bank's effective timing offsets [rad] from the resolved bank's mean
    moment at dead head and at the rated load (see the module docstring)."""
    (x0, s0), (x1, s1) = piston_moment_share(0.0), piston_moment_share(1.0)
    slope = (s1 - s0) / (x1 - x0)
    full, zero = s0 + slope * (1.0 - x0), s0 - slope * x0
    return {"piston_bank.timing_offset_1": math.asin(full / 2), "piston_bank.timing_offset_2": math.asin(full / 2),
            "piston_bank.timing_offset_zero_stroke": math.asin(zero / 2)}


if __name__ == "__main__":
    assert INPUT_SPECS  # inputs at their rated defaults
    for name, value in (moment_offsets() if "--moments" in sys.argv else calibrate()).items():
        print(f"{name} = {value:.6g}")
