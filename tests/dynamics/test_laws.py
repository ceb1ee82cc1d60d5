"""Constitutive laws, each against a hand calculation or its defining property."""

import math

import numpy as np
import pytest

from dynamics.blocks import leakage_gaps, piston_bank
from dynamics.fluid import effective_bulk_modulus
from dynamics.laws.contact import end_stop_force
from dynamics.laws.friction import karnopp_friction
from dynamics.laws.orifice import critical_pressure, orifice_flow, rounded_edge_gap

RHO, MU = 813.0, 6.65e-3


def test_orifice_tends_to_turbulent_law_and_is_linear_near_zero():
    area, cd, p_cr = 3.7e-6, 0.62, 2.0e3
    dp = 160e5
    turbulent = cd * area * math.sqrt(2 * dp / RHO)
    assert orifice_flow(cd, area, dp, RHO, p_cr) == pytest.approx(turbulent, rel=1e-6)
    assert orifice_flow(cd, area, -dp, RHO, p_cr) == pytest.approx(-turbulent, rel=1e-6)
    slope0 = orifice_flow(cd, area, 1e-3, RHO, p_cr) / 1e-3
    slope1 = orifice_flow(cd, area, 2e-3, RHO, p_cr) / 2e-3
    assert np.isfinite(slope0) and slope0 == pytest.approx(slope1, rel=1e-6)


def test_critical_pressure_gives_the_transition_reynolds_number():
    cd, d_h, re = 0.62, 1e-4, 150.0
    p_cr = critical_pressure(re, MU, RHO, cd, d_h)
    velocity = cd * math.sqrt(2 * p_cr / RHO)
    assert RHO * velocity * d_h / MU == pytest.approx(re, rel=1e-9)


def test_rounded_edge_gap_is_continuous_and_has_the_right_limits():
    c, r = 4e-6, 2.5e-6
    assert rounded_edge_gap(-r - 1e-9, c, r) == c
    assert rounded_edge_gap(-r + 1e-12, c, r) == pytest.approx(c, rel=1e-6)
    assert rounded_edge_gap(0.0, c, r) == pytest.approx(math.hypot(r, c + r) - r)
    big = 1e-3
    assert rounded_edge_gap(big, c, r) == pytest.approx(big, rel=0.01)
    # erosion opens the null gap: 50 um edges leak through a much wider gap than 2.5 um ones
    assert rounded_edge_gap(0.0, c, 50e-6) > 4 * rounded_edge_gap(0.0, c, r)


def test_karnopp_sticks_below_breakaway_and_slips_above():
    m, fs, fc = 4e-3, 25.0, 0.2
    args = (m, fs, fc, 1e-3, 1e-4, 1e-4)
    assert karnopp_friction(0.0, 10.0, *args) == pytest.approx(10.0)  # stuck: cancels it
    assert karnopp_friction(0.0, -10.0, *args) == pytest.approx(-10.0)
    assert karnopp_friction(0.0, 30.0, *args) == pytest.approx(fs)  # breaks away
    sliding = karnopp_friction(0.05, 0.0, *args)  # well past the Stribeck velocity
    assert sliding == pytest.approx(fc, rel=1e-6)
    assert karnopp_friction(-0.05, 0.0, *args) == pytest.approx(-fc, rel=1e-6)


def test_end_stop_pushes_back_and_never_pulls():
    assert end_stop_force(0.5, 0.0, -1.0, 1.0, 1e6, 10.0, 1e-3) == 0.0
    assert end_stop_force(1.001, 0.0, -1.0, 1.0, 1e6, 10.0, 1e-3) == pytest.approx(-1e3)
    assert end_stop_force(-1.001, 0.0, -1.0, 1.0, 1e6, 10.0, 1e-3) == pytest.approx(1e3)
    assert end_stop_force(1.0 + 1e-9, -1e3, -1.0, 1.0, 1e6, 10.0, 1e-3) == 0.0


def test_leakage_is_cubic_in_the_gap():
    land = leakage_gaps.log_ratio(2.6e-3, 5.2e-3)
    assert land == pytest.approx(math.log(2.0), rel=1e-15)
    q1 = leakage_gaps.slipper_flow(1.4e7, 7.9e-6, land, MU)
    q2 = leakage_gaps.slipper_flow(1.4e7, 12e-6, land, MU)
    assert q2 / q1 == pytest.approx((12 / 7.9) ** 3, rel=1e-9)
    assert q2 / q1 == pytest.approx(3.5, abs=0.05)  # "about 3.5 times"
    p1 = leakage_gaps.piston_bore_flow(1.58e7, 9e-3, 10e-6, 16e-3, 0.6, MU)
    p2 = leakage_gaps.piston_bore_flow(1.58e7, 9e-3, 20e-6, 16e-3, 0.6, MU)
    assert p2 / p1 == pytest.approx(8.0, rel=1e-9)


def test_displacement_matches_the_datasheet_and_scales_with_piston_count():
    d9 = piston_bank.displacement(math.radians(15.5), 9.0, 9e-3, 20e-3)
    assert d9 == pytest.approx(6.35e-6, rel=2e-3)  # 6.35 cm^3/rev
    d7 = piston_bank.displacement(math.radians(15.5), 7.0, 9e-3, 20e-3)
    assert d7 / d9 == pytest.approx(7 / 9)


def test_bulk_modulus_softens_with_air_at_low_pressure():
    e_high = effective_bulk_modulus(160e5, 1.5e9, 0.005, 1.4, 101325.0, 2e3)
    e_low = effective_bulk_modulus(0.0, 1.5e9, 0.005, 1.4, 101325.0, 2e3)
    assert 0.97 * 1.5e9 < e_high < 1.5e9
    assert e_low < 0.1 * 1.5e9
    assert effective_bulk_modulus(160e5, 1.5e9, 0.0, 1.4, 101325.0, 2e3) == 1.5e9


def test_active_spans():
    from dynamics.signals import active_spans

    t = np.arange(10) * 0.1
    mask = np.array([0, 1, 1, 0, 0, 1, 0, 0, 1, 1], dtype=bool)
    assert np.allclose(active_spans(t, mask), [(0.1, 0.3), (0.5, 0.6), (0.8, 0.9)])
    assert active_spans(t, np.zeros(10, bool)) == []
