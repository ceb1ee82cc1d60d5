"""Inlet and cavitation (physics III): the suction-port pressure is a scenario signal; near
the vapour pressure the oil's modulus collapses, so a chamber that cannot fill holds vapour
instead of reaching vacuum, and the mean-value bank loses the unfilled volume."""

import math

import numpy as np
import pytest

from dynamics import fluid
from dynamics.blocks import piston_bank
from dynamics.blocks.shaft import RATED_SPEED
from dynamics.compiled import compiled_model, tolerances
from dynamics.fidelity import run_in
from dynamics.layout import INPUT_SPECS, N_SIGNALS, PARAMETER_SPECS, piston_layout
from dynamics.simulator import Case, input_tables, simulate
from dynamics import signals as sg
from pump_env import scenarios

P_ATM = PARAMETER_SPECS["fluid.atmospheric_pressure"].default
P_VAP = PARAMETER_SPECS["fluid.vapour_pressure"].default
OIL = (1.5e9, 0.005, 1.4, P_ATM, P_VAP)


def _old_modulus(p_gauge):
    """The air-only mixture of model 2.3, for comparison away from the vapour band."""
    e_liquid, air0, n, p_atm, p_vap = OIL
    p_abs = max(p_gauge + p_atm, p_vap)
    r = air0 / (1.0 - air0) * (p_atm / p_abs) ** (1.0 / n)
    return 1.0 / ((1.0 / (1.0 + r)) / e_liquid + (r / (1.0 + r)) / (n * p_abs))


def test_vapour_changes_nothing_away_from_the_vapour_pressure():
    for p in (0.0, 2e5, 160e5, 350e5):
        assert fluid.effective_bulk_modulus(p, *OIL) == pytest.approx(_old_modulus(p), rel=1e-9)
        assert fluid.mixture(p, *OIL)[1] == pytest.approx(1.0, abs=1e-9)
    # 0.3 bar absolute, where the rated chambers dip: within 1 %
    assert fluid.effective_bulk_modulus(-0.7e5, *OIL) == pytest.approx(_old_modulus(-0.7e5), rel=1e-2)


def test_the_modulus_collapses_at_the_vapour_pressure_and_inflow_fills_vapour():
    at_vapour = P_VAP - P_ATM
    assert fluid.vapour_share(P_VAP, P_VAP) == pytest.approx(1.0)
    # the air-only mixture stays at tens of kPa there; with vapour it falls to the band's width
    assert _old_modulus(at_vapour) > 3e4
    assert fluid.effective_bulk_modulus(at_vapour, *OIL) < 2.5 * fluid.CAVITATION_BAND
    # far below vacuum a trial state stays finite and soft
    deep = fluid.effective_bulk_modulus(-3e5, *OIL)
    assert np.isfinite(deep) and deep == pytest.approx(fluid.CAVITATION_BAND, rel=1e-6)
    # liquid flowing in brings no vapour: it fills more than its volume of the mixture
    assert fluid.mixture(at_vapour, *OIL)[1] > 1.9


def _loss(p_inlet_gauge, omega=RATED_SPEED, beta=math.radians(15.5)):
    spec = {n: s.default for n, s in PARAMETER_SPECS.items()}
    rho = fluid.density_at(60.0, spec["fluid.density"], spec["fluid.expansion"])
    b = "piston_bank."
    grow = 0.25 * math.pi * spec[b + "piston_diameter"] ** 2 * spec[b + "pitch_radius"] * math.tan(beta)
    return piston_bank.unfilled_volume(
        grow, omega, p_inlet_gauge + P_ATM, P_VAP, rho, spec[b + "port.area"], spec[b + "port.discharge_coefficient"], spec[b + "port.transition_pressure"],
        spec[b + "port.ramp"], spec[b + "decompression_angle"], spec[b + "suction_groove.length"],
        spec[b + "suction_groove.area"])


def test_the_mean_value_filling_loss_grows_as_the_inlet_falls_and_the_speed_rises():
    stroke = 2 * 0.25 * math.pi * 9e-3 ** 2 * 20e-3 * math.tan(math.radians(15.5))
    assert _loss(0.0) == 0.0 and _loss(-0.4e5) == 0.0  # the reservoir's pressure fills every chamber
    losses = [_loss(p) for p in (-0.55e5, -0.6e5, -0.7e5, -0.8e5, -0.9e5)]
    assert np.all(np.diff(losses) > 0) and 0.0 < losses[0] < 0.2 * stroke < losses[-1] < stroke
    assert _loss(-0.6e5, omega=1.2 * RATED_SPEED) > 1.5 * _loss(-0.6e5)  # overspeed cavitates more
    assert _loss(-0.6e5, beta=0.0) == 0.0  # no stroke, nothing to fill
    # no head at all: the whole stroke is vapour
    assert _loss(P_VAP - P_ATM) == pytest.approx(stroke, rel=1e-12)


def test_an_inlet_at_or_below_the_vapour_pressure_is_refused_naming_the_field():
    with pytest.raises(scenarios.ScenarioError, match="inlet_pressure"):
        scenarios.from_dict({"base": "rated", "inlet_pressure": {"kind": "constant", "value": -2e5}})
    with pytest.raises(ValueError, match="vapour pressure"):  # within range, but a thin atmosphere
        scenarios.from_dict({"base": "rated", "inlet_pressure": {"kind": "constant", "value": -0.6e5},
                             "parameters": {"fluid.atmospheric_pressure": 6.0e4}})
    assert INPUT_SPECS["inlet.pressure"][3] == 0.0  # the default is the reservoir's own pressure


def test_the_inlet_pressure_reaches_the_bank_and_the_p_in_signal():
    case = scenarios.from_dict({"base": "rated", "duration": 0.2,
                                "inlet_pressure": {"kind": "constant", "value": -0.6e5}}).case()
    low, healthy = simulate(case), simulate(scenarios.builtin("rated").case())
    assert np.allclose(low["p_in"], -0.6e5) and np.allclose(healthy["p_in"], 0.0)
    # the rated pump has 2 % of stroke in hand: a 7.7 L/min filling loss puts it on its stop
    assert low["q_precompression"][-1] > healthy["q_precompression"][-1] + 6.0 / 6e4
    assert low["p_out"][-1] < 150e5 < 159.9e5 < healthy["p_out"][-1]


@pytest.mark.slow
def test_a_chamber_that_cannot_fill_holds_vapour_not_vacuum():
    """At piston fidelity, 0.7 bar below the reservoir at rated speed: along a revolution
    every chamber's absolute pressure stays above zero (model 2.3 pulled it below vacuum),
    and the suction stroke holds it near the vapour pressure."""
    model = compiled_model(9)
    lay = piston_layout(9)
    case = Case(duration=1.0, pistons=9, inputs={"inlet.pressure": sg.constant(-0.7e5)})
    params = lay.parameter_vector({})[None, :]
    u0 = np.array([[s(0.0) for s in case.channel_signals()]])
    rtol, atol = tolerances(1e-4, lay)
    y = run_in(model, [case], params, u0, rtol, atol, np.empty(1, dtype=np.int64))[0]
    held = input_tables([case])
    out, stats = np.empty((1, 2, N_SIGNALS)), np.zeros((1, 4), dtype=np.int64)
    lows = []
    dt = 2 * math.pi / RATED_SPEED / 180
    for _ in range(180):
        y_next = np.empty((1, lay.n_states))
        model.integrate_batch(y[None, :].copy(), params, *held, np.array([[0.0, dt]]), rtol, atol,
                              np.inf, 10**6, out, stats, y_next, np.ones(1, dtype=np.bool_))
        assert stats[0, 0] == 0
        y = y_next[0]
        lows.append(min(y[getattr(lay.S, f"piston_{k}_pressure")] for k in range(1, 10)) + P_ATM)
    assert 0.0 < min(lows) < P_VAP + 10 * fluid.CAVITATION_BAND
