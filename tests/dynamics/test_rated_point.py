"""The rated point of the seed paper (section 3.2.2), and the calibration behind it."""

import math

import pytest

from dynamics.calibration import calibrate
from dynamics.layout import PARAMETER_SPECS

LPM = 6e4


def test_rated_point_is_held(builtin_run):
    tr = builtin_run("rated")
    assert tr.ok
    assert tr["speed"][-1] * 60 / (2 * math.pi) == pytest.approx(4600.0)
    assert abs(tr["p_out"][-1] - 160e5) <= 2e5  # +/- 2 bar
    assert tr["q_out"][-1] * LPM == pytest.approx(27.17, rel=0.01)  # +/- 1 %
    assert abs(tr["q_case"][-1] * LPM - 0.63) <= 0.03  # +/- 0.03 L/min
    assert tr["q_relief"].max() == 0.0
    # a steady state: nothing drifts over the second
    assert abs(tr["p_out"][-1] - tr["p_out"][0]) < 1e3


def test_shaft_power_exceeds_hydraulic_power_with_a_plausible_efficiency(builtin_run):
    tr = builtin_run("rated")
    hydraulic = tr["p_out"][-1] * tr["q_out"][-1]
    shaft = tr["torque"][-1] * tr["speed"][-1]
    assert 0.80 < hydraulic / shaft < 0.97


def test_defaults_are_the_calibrated_values():
    for name, value in calibrate().items():
        assert PARAMETER_SPECS[name].default == pytest.approx(value, rel=1e-4), name
