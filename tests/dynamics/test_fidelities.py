"""The two fidelities agree (physics III): on every built-in scenario the outlet pressure
averaged over each revolution is within 1.5 bar RMS of the other fidelity's, except where a
jam's stick-slip cycle is a limit cycle whose phase drifts; there they tell the same story,
opening for opening."""

import numpy as np
import pytest

from dynamics.layout import RATED_SPEED
from dynamics.simulator import simulate_batch
from pump_env import scenarios
from tests.helpers import load_script

pytestmark = pytest.mark.slow

RATE = 20_000.0


def _both(name):
    base = {"base": name, "output_rate": RATE}
    mean, = simulate_batch([scenarios.from_dict(base).case()])
    piston, = simulate_batch([scenarios.from_dict({**base, "fidelity": "piston"}).case()])
    return mean, piston


def _rms_apart(mean, piston):
    report = load_script("benchmarks/physics_report.py")
    period = 2 * np.pi / RATED_SPEED
    _, a = report.revolution_means(mean.t, mean["p_out"], period)
    _, b = report.revolution_means(piston.t, piston["p_out"], period)
    return np.sqrt(np.mean((a - b) ** 2))


def _openings(run, gap=0.005):
    """(start, duration) [s] of each opening of the relief valve, flickers closer than
    ``gap`` merged."""
    open_ = run["q_relief"] > 1e-7
    edges = np.diff(open_.astype(int))
    spans = []
    for a, b in zip(run.t[np.flatnonzero(edges == 1) + 1], run.t[np.flatnonzero(edges == -1) + 1]):
        if spans and a - spans[-1][1] < gap:
            spans[-1][1] = b
        else:
            spans.append([a, b])
    return [(a, b - a) for a, b in spans]


@pytest.mark.parametrize("name", ["rated", "paper-erosion-new", "paper-erosion-worn", "paper-jamming-healthy",
                                  "jam-at-closure"])
def test_the_fidelities_agree_per_revolution(name):
    """README: 0.13 bar RMS at rated, 0.09 and 0.08 on the erosion tests, 1.04 on the
    healthy cycle, 1.57 on jam-at-closure (its stick-slip drifts least)."""
    limit = {"rated": 0.3e5, "paper-erosion-new": 0.3e5, "paper-erosion-worn": 0.3e5}.get(name, 1.6e5)
    assert _rms_apart(*_both(name)) < limit


@pytest.mark.parametrize("name", ["paper-jamming", "jam-at-closure"])
def test_on_a_jam_the_fidelities_tell_the_same_story(name):
    """The stick-slip cycle's phase drifts (paper-jamming: 4.27 bar RMS apart, a few ms by
    the third cycle on ramps of thousands of bar per second), but the story is the same:
    as many openings of the relief valve, each starting within 10 ms of the other
    fidelity's and as long within 5 ms or 5 %, and the cycle's range within 1 bar."""
    mean, piston = _both(name)
    a, b = _openings(mean), _openings(piston)
    assert len(a) == len(b) >= 2
    for (start_a, length_a), (start_b, length_b) in zip(a, b):
        assert abs(start_a - start_b) < 0.01 and abs(length_a - length_b) < max(0.005, 0.05 * length_a)
    for pick in (np.min, np.max):
        window = [(run.t > 0.5) & (run.t < 1.1) for run in (mean, piston)]
        assert abs(pick(mean["p_out"][window[0]]) - pick(piston["p_out"][window[1]])) < 1e5


def test_on_a_cavitating_inlet_the_fidelities_lose_the_same_flow():
    """low-inlet: the mean-value filling loss (a sweep of the suction kidney) is within
    1 L/min of the resolved chambers' (README: 7.8 against 8.5 L/min on the stop at 0.6 bar
    below the reservoir). On its stop the pump's pressure follows the loading valve's
    square law, 2p/Q ≈ 12 bar per L/min there, so the fidelities' pressures stand 7.4 bar
    apart (3.45 bar RMS over the run): a tested reason, not a 1.5 bar agreement."""
    mean, piston = _both("low-inlet")
    hold = [run.t > 1.05 for run in (mean, piston)]
    lost = [run["q_precompression"][w].mean() * 6e4 for run, w in zip((mean, piston), hold)]
    p_hold = [run["p_out"][w].mean() for run, w in zip((mean, piston), hold)]
    assert 6.0 < lost[0] < lost[1] < lost[0] + 1.0
    assert 120e5 < p_hold[1] < p_hold[0] < p_hold[1] + 10e5 < 145e5
    before = [run["p_out"][run.t < 0.2].mean() for run in (mean, piston)]
    assert abs(before[0] - before[1]) < 0.3e5  # the healthy start agrees as at rated
    assert _rms_apart(mean, piston) < 4e5
