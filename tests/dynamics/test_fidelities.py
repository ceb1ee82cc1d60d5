"""The two fidelities agree (physics III): on every built-in scenario the outlet pressure
averaged over each revolution is within 1.5 bar RMS of the other fidelity's, except where a
jam's stick-slip cycle is a limit cycle whose phase drifts; there they tell the same story,
relief episode for relief episode. What the outlet line (piston fidelity only) adds, the
hammer of a step closure and the relief valve's chatter, is tested as such."""

import numpy as np
import pytest

from dynamics.layout import RATED_SPEED
from dynamics.signals import active_spans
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


def _relief_episodes(run, gap=0.01):
    """(start [s], duration [s], volume relieved [m³]) of each episode of the relief valve
    relieving, openings closer than ``gap`` merged (the valve chattering on the outlet
    line's mode at piston fidelity is one episode)."""
    spans = []
    for a, b in active_spans(run.t, run["q_relief"] > 1e-7):
        if spans and a - spans[-1][1] < gap:
            spans[-1][1] = b
        else:
            spans.append([a, b])
    return [(a, b - a, run["q_relief"][(run.t >= a) & (run.t <= b)].sum() / RATE) for a, b in spans]


#: Relieved volume [m³] below which an episode is a flick, not part of a jam's story: the
#: outlet line's hammer at piston fidelity (dynamics/blocks/outlet_line.py), 0.3 cm³.
FLICK = 0.5e-6


@pytest.mark.parametrize("name", ["rated", "paper-erosion-new", "paper-erosion-worn", "paper-jamming-healthy"])
def test_the_fidelities_agree_per_revolution(name):
    """README: 0.25 bar RMS at rated, 0.22 and 0.17 on the erosion tests, 1.10 on the
    healthy cycle."""
    limit = {"rated": 0.3e5, "paper-erosion-new": 0.3e5, "paper-erosion-worn": 0.3e5}.get(name, 1.5e5)
    assert _rms_apart(*_both(name)) < limit


@pytest.mark.parametrize("name", ["paper-jamming", "jam-at-closure"])
def test_on_a_jam_the_fidelities_tell_the_same_story(name):
    """The stick-slip cycle's phase drifts (paper-jamming: 5.4 bar RMS apart, a few ms by
    the third cycle on ramps of thousands of bar per second), but the story is the same:
    as many episodes of the relief valve relieving, each starting within 15 ms of the other
    fidelity's and relieving the same volume within 10 %, and the cycle's low within 1 bar.
    Left out on both sides: flicks of under 0.5 cm³. At piston fidelity the relief valve
    chatters on the outlet line while it relieves, so the cycle's high at the port is up
    to 5 bar above the mean-value model's."""
    mean, piston = _both(name)
    a, b = ([e for e in _relief_episodes(run) if e[2] > FLICK] for run in (mean, piston))
    assert len(a) == len(b) >= 2
    for (start_a, _, volume_a), (start_b, _, volume_b) in zip(a, b):
        assert abs(start_a - start_b) < 0.015 and abs(volume_a - volume_b) < 0.1 * volume_a
    window = [(run.t > 0.5) & (run.t < 1.1) for run in (mean, piston)]
    low, high = ([pick(run["p_out"][w]) for run, w in zip((mean, piston), window)] for pick in (np.min, np.max))
    assert abs(low[0] - low[1]) < 1e5 and 0 < high[1] - high[0] < 5e5


def test_a_step_closure_hammers_the_outlet_line_at_piston_fidelity_only():
    """The documented difference of the healthy cycle: its step closure at 0.25 s stops the
    outlet line's flow against the circuit, and the surge flicks the relief valve open once
    at piston fidelity, for under 5 ms and under 0.5 cm³; the mean-value model, without a
    line, never opens it, nor does piston fidelity with a line too short to hammer (1 cm)."""
    mean, piston = _both("paper-jamming-healthy")
    short, = simulate_batch([scenarios.from_dict({"base": "paper-jamming-healthy", "output_rate": RATE,
                                                  "fidelity": "piston",
                                                  "parameters": {"line.length": 0.01}}).case()])
    assert _relief_episodes(mean) == [] and _relief_episodes(short) == []
    (start, duration, volume), = _relief_episodes(piston)
    assert 0.25 < start < 0.26 and duration < 0.005 and volume < FLICK


def test_on_a_cavitating_inlet_the_fidelities_lose_the_same_flow():
    """low-inlet: the mean-value filling loss (a sweep of the suction kidney) is within
    1 L/min of the resolved chambers' (README: 7.8 against 8.1 L/min on the stop at 0.6 bar
    below the reservoir). On its stop the pump's pressure follows the loading valve's
    square law, 2p/Q ≈ 12 bar per L/min there, so the fidelities' pressures stand 2.9 bar
    apart (2.05 bar RMS over the run): a tested reason, not a 1.5 bar agreement."""
    mean, piston = _both("low-inlet")
    hold = [run.t > 1.05 for run in (mean, piston)]
    lost = [run["q_precompression"][w].mean() * 6e4 for run, w in zip((mean, piston), hold)]
    p_hold = [run["p_out"][w].mean() for run, w in zip((mean, piston), hold)]
    assert 6.0 < lost[0] < lost[1] < lost[0] + 1.0
    assert 120e5 < p_hold[1] < p_hold[0] < p_hold[1] + 5e5 < 145e5
    before = [run["p_out"][run.t < 0.2].mean() for run in (mean, piston)]
    assert abs(before[0] - before[1]) < 0.3e5  # the healthy start agrees as at rated
    assert _rms_apart(mean, piston) < 3e5
