"""Volume balance of the pump over a dynamic run.

Control volume: the pump (piston bank, outlet gallery, compensator, control chamber,
case). In: geometric flow drawn from the inlet and suction-side leakage; out: delivered
flow, case drain and pre-compression back-flow; the rest is stored by compressibility
and by the stroking piston's travel.
"""

import math

import numpy as np
from scipy.integrate import trapezoid

from dynamics.blocks import stroking_piston
from dynamics.fluid import effective_bulk_modulus
from dynamics.layout import PARAMETER_SPECS
from dynamics.simulator import simulate
from pump_env import scenarios


def _p(name):
    return PARAMETER_SPECS[name].default


def _compliance(p):
    fluid = [_p(f"fluid.{k}") for k in ("bulk_modulus", "air_fraction", "polytropic_index",
                                        "atmospheric_pressure", "vapour_pressure")]
    return np.array([1.0 / effective_bulk_modulus(x, *fluid) for x in p])


def _stored(volume, p):
    """Volume [m^3] taken up by compressing a chamber of ``volume`` (array over time)."""
    c = _compliance(p)
    return np.sum(0.5 * (volume[1:] * c[1:] + volume[:-1] * c[:-1]) * np.diff(p))


def test_volume_balance_over_paper_jamming():
    case = scenarios.builtin("paper-jamming").case()
    case.output_rate = 20000.0
    tr = simulate(case)
    assert tr.ok
    t = tr.t
    q_in = trapezoid(tr["q_geometric"] + tr["q_leak_suction"], t)
    q_outflows = trapezoid(tr["q_out"] + tr["q_case"] + tr["q_precompression"], t)
    beta = tr["swash_angle"]
    v_ctl = np.array([stroking_piston.chamber_volume(
        b, math.tan(_p("swashplate.max_angle")), _p("stroking_piston.diameter"), _p("stroking_piston.lever"),
        _p("stroking_piston.dead_volume")) for b in beta])
    stored = (_stored(np.full(t.size, _p("outlet.volume")), tr["p_out"])
              + _stored(np.full(t.size, _p("case.volume")), tr["p_case"])
              + _stored(np.full(t.size, _p("compensator.annulus.volume")), tr["p_annulus"])
              + _stored(v_ctl, tr["p_control"])
              + (v_ctl[-1] - v_ctl[0]))
    imbalance = q_in - q_outflows - stored
    assert abs(imbalance) < 0.005 * q_in
    # and the balance is not trivially met: storage and pre-compression are not negligible
    assert abs(trapezoid(tr["q_precompression"], t)) > 0.01 * q_in
