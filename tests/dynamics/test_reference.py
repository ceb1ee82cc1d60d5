"""The compiled integrator against scipy's Radau at rtol 1e-8:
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


def test_compiled_kernel_equals_its_plain_python_source(tmp_path):
    """The reference run with numba disabled evaluates the equations as plain Python and
    numpy; the compiled integrator must agree with it (0.3 s of paper-jamming: steady
    state, the valve closure and the pressure spike)."""
    import subprocess
    import sys

    from dynamics.layout import parameter_vector
    from dynamics.simulator import steady_states, tolerances

    case = scenarios.builtin("paper-jamming").case()
    case.duration = 0.3
    u0 = np.array([[s(0.0) for s in case.channel_signals()]])
    y0 = steady_states(parameter_vector(case.parameters)[None], u0, *tolerances(1e-10, 1e-10))[0]
    np.save(tmp_path / "y0.npy", y0)
    script = (
        "import numpy as np, sys\n"
        "from pump_env import scenarios\n"
        "from dynamics.reference import solve_reference\n"
        "c = scenarios.builtin('paper-jamming').case(); c.duration = 0.3\n"
        "r = solve_reference(c, rtol=1e-7, atol_factor=1e-7, y0=np.load(sys.argv[1]))\n"
        "assert r.ok, r.status\n"
        "np.save(sys.argv[2], np.stack([r['p_out'], r['swash_angle']]))\n"
    )
    env = {**__import__("os").environ, "NUMBA_DISABLE_JIT": "1"}
    subprocess.run([sys.executable, "-c", script, str(tmp_path / "y0.npy"), str(tmp_path / "out.npy")],
                   check=True, env=env, timeout=600)
    plain = np.load(tmp_path / "out.npy")
    fast = simulate(case)
    assert np.sqrt(np.mean((fast["p_out"] - plain[0]) ** 2)) < 0.5e5
    assert np.abs(np.degrees(fast["swash_angle"] - plain[1])).max() < 0.1
    assert fast["p_out"].max() - fast["p_out"][0] > 40e5  # the closure spike is in the window
