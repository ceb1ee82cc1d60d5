"""The compiled integrator against scipy's Radau at rtol 1e-8 (pump-model.md):
outlet pressure within 0.5 bar RMS and swash angle within 0.1 deg."""

import numpy as np
import pytest

from dynamics.reference import solve_reference
from dynamics.simulator import simulate
from pump_env import scenarios


@pytest.mark.parametrize("name", ["paper-jamming", "paper-erosion-new"])
def test_compiled_integrator_matches_reference(name):
    case = scenarios.builtin(name).case()
    ref = solve_reference(case, rtol=1e-8, atol_factor=1e-8)
    fast = simulate(case)
    assert ref.ok and fast.ok
    dp = fast["p_out"] - ref["p_out"]
    dbeta = np.degrees(fast["swash_angle"] - ref["swash_angle"])
    assert np.sqrt(np.mean(dp ** 2)) < 0.5e5
    assert np.sqrt(np.mean(dbeta ** 2)) < 0.1
    assert np.abs(dbeta).max() < 0.5
