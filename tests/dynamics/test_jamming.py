"""Jamming (seed paper, section 3.2.2 (a), figure 13) with a clean spool that does not hunt.

A jam is a contaminant lodged at the supply metering edge: it adds breakaway friction
(stiction) and may block part of that edge (obstruction), two components drawn apart
(:mod:`dynamics.blocks.compensator`, :mod:`faults.schedules`); the paper's has both. The pump then runs
open loop, the pressure climbs until the pilot force beats the breakaway force and the
spool sticks and slips until the jam clears, and the story is the same whatever the
onset, on a settled pump as on one caught at flow.
"""

import numpy as np
import pytest

from dynamics.signals import active_spans
from faults.schedules import JAM_RELEASE
from pump_env import scenarios

A_SENSE = 4e-6  # compensator.sensing_area [m^2]
ONSETS = (0.49, 0.50, 0.51, 0.52, 0.53)  # the paper's onset moved over a 40 ms window [s]


def _relief_open(tr):
    return tr["q_relief"] > 1e-7


def _jam(onset, force=25.0, duration=0.6, obstruction=0.974):
    data = scenarios.builtin("paper-jamming-healthy").model_dump()
    data.pop("base", None)
    data["faults"] = [{"kind": "jamming", "onset": onset, "duration": duration, "value": force,
                       "obstruction": obstruction}]
    return scenarios.from_dict(data).case()


def test_healthy_cycle_regulates_without_relief(builtin_run):
    tr = builtin_run("paper-jamming-healthy")
    assert tr.ok
    assert not _relief_open(tr).any()
    t, p = tr.t, tr["p_out"]
    assert 226.5e5 < p[(t > 0.25) & (t < 0.3)].max() < 228e5  # the closure spike: 227 bar, under cracking
    assert tr["swash_angle"][(t > 0.3) & (t < 0.4)].min() < np.radians(0.5)  # destroked
    settled = (t > 1.4)
    assert np.all(np.abs(p[settled] - 160e5) < 5e5)  # back to regulation after reopening


def _slips(tr, start, end):
    """Times [s] in (start, end) at which the spool starts moving (faster than 1 mm/s)."""
    moving = np.abs(np.gradient(tr["x_spool"], tr.t)) > 1e-3
    times = tr.t[np.flatnonzero(np.diff(moving.astype(int)) == 1) + 1]
    return times[(times > start) & (times < end)]


def _open_spans(tr):
    """(start time [s], duration [s]) of each opening of the relief valve."""
    return [(a, b - a) for a, b in active_spans(tr.t, _relief_open(tr))]


def test_the_papers_jam_climbs_slips_cycles_and_opens_the_relief_three_times_at_every_onset():
    """Figure 13 at every onset over the paper's 40 ms window: the contaminant blocks 97.4 %
    of the supply edge, so the pressure climbs open loop from the onset until the pilot
    force beats the 25 N breakaway (41 to 44 ms later; the paper: 62 ms), then the spool
    sticks and slips in a limit cycle until the jam clears, and the pump regulates
    normally after. Through the 2.6 % left open each slip destrokes the pump slowly, so the
    pressure overshoots the breakaway to the relief valve's cracking pressure: it opens
    three times, for 25 to 31 ms at the first slip and about 31 ms twice later (the paper:
    up to three times, a few tens of ms; the README); at some onsets a flick of 2 ms
    follows the first opening."""
    from dynamics.simulator import simulate_batch

    runs = simulate_batch([_jam(o) for o in ONSETS])
    story = []
    for onset, tr in zip(ONSETS, runs):
        assert tr.ok
        t, p = tr.t, tr["p_out"]
        slips = _slips(tr, onset, onset + 0.6)
        i0, i1 = np.searchsorted(t, onset), np.searchsorted(t, slips[0])
        assert 0.040 < slips[0] - onset < 0.045  # the README: "41 to 44 ms later"
        assert np.all(np.diff(p[i0 + 10:i1]) > 0)  # the open-loop climb
        assert (p[i1] - p[i0]) * A_SENSE == pytest.approx(25.0, rel=0.1)
        assert 219.5e5 < p[i1] < 225e5  # "at 220 to 224 bar"
        assert len(slips) >= 5  # the limit cycle
        spans = [(a, d) for a, d in _open_spans(tr) if d > 0.005]
        flicks = [d for _, d in _open_spans(tr) if d <= 0.005]
        assert len(spans) == 3 and all(onset < a < onset + 0.6 for a, _ in spans)
        assert len(flicks) <= 1 and all(d < 0.003 for d in flicks)
        assert 0 < spans[0][0] - slips[0] < 0.01 and 0.024 < spans[0][1] < 0.032  # "25 to 31 ms", at the first slip
        assert all(0.029 < d < 0.034 for _, d in spans[1:])  # "about 31 ms"
        during = (t > slips[0]) & (t < onset + 0.6)
        story.append((len(slips), p[during].min(), p[during].max()))
        assert np.all(np.abs(p[t > 1.4] - 160e5) < 5e5)
    counts, lows, highs = np.array(story).T
    assert np.all(np.abs(highs - 231.5e5) < 1e5) and np.all(np.abs(lows - 131.7e5) < 1.5e5)
    assert np.ptp(counts) <= 1 and np.ptp(highs) < 2e5 and np.ptp(lows) < 3e5  # the same story


def test_half_the_supply_edge_blocked_slips_at_the_papers_time_and_never_opens_the_relief():
    """The trade the paper's scenario makes (README): with half the edge blocked
    the first slip comes 64 to 112 ms after the onset, nearer the paper's 62 ms, but each slip
    destrokes the pump at once and the cycle's highs stay at the breakaway, 222 to 225 bar,
    under the 230 bar cracking pressure."""
    from dynamics.simulator import simulate_batch

    runs = simulate_batch([_jam(o, obstruction=0.5) for o in ONSETS])
    for onset, tr in zip(ONSETS, runs):
        assert tr.ok
        slips = _slips(tr, onset, onset + 0.6)
        assert 0.063 < slips[0] - onset < 0.113 and len(slips) >= 5  # "64 to 112 ms"
        assert not _relief_open(tr).any()
        assert 222e5 < tr["p_out"][(tr.t > slips[0]) & (tr.t < onset + 0.6)].max() < 226e5


def test_a_frozen_spool_alone_finds_an_equilibrium_the_blockage_makes_the_jam_climb(builtin_run):
    """Why the paper's jam blocks the supply edge: with friction alone (obstruction 0) the
    frozen valve is a pressure divider and the dead-head pump finds a nearby equilibrium,
    short of the breakaway, by how much depending on the onset (the README: "0 to 61 bar")."""
    from dynamics.simulator import simulate_batch

    healthy = builtin_run("paper-jamming-healthy")
    runs = simulate_batch([_jam(o, obstruction=0.0) for o in ONSETS])
    rises = []
    for onset, tr in zip(ONSETS, runs):
        window = (tr.t >= onset) & (tr.t < onset + 0.6 - JAM_RELEASE)
        assert np.ptp(tr["x_spool"][window]) < 1e-6  # stuck, never slips until the jam clears
        assert not _relief_open(tr).any()
        rises.append((tr["p_out"] - healthy["p_out"])[window].max() / 1e5)
    assert min(rises) < 0.5 and 60.0 < max(rises) < 62.0 < 25.0 / A_SENSE / 1e5


def test_a_jam_caught_at_flow_before_the_closure_tells_the_same_story_at_every_onset():
    """Caught at rated flow (onsets 0.20..0.24 s), the blocked supply edge raises the
    pressure a little before the closure at 0.25 s; the closure then drives it to the
    breakaway at once and through the relief valve, which opens for about 230 ms, and the
    spool cycles as in the paper's figure 13 until the jam clears, opening it once more
    for about 31 ms."""
    from dynamics.simulator import simulate_batch

    onsets = (0.20, 0.21, 0.22, 0.23, 0.24)
    runs = simulate_batch([_jam(o) for o in onsets])
    for onset, tr in zip(onsets, runs):
        assert tr.ok
        t, p = tr.t, tr["p_out"]
        slips = _slips(tr, onset, onset + 0.6)
        assert 0.25 < slips[0] < 0.26 and len(slips) >= 4
        spans = _open_spans(tr)
        assert len(spans) == 2 and 0.25 < spans[0][0] < 0.26 and 0.22 < spans[0][1] < 0.235
        assert 0.028 < spans[1][1] < 0.035
        assert np.all(np.abs(p[t > 1.4] - 160e5) < 5e5)
    peaks = [tr["p_out"].max() for tr in runs]
    assert np.ptp(peaks) < 2.5e5  # the same story: it does not depend on the onset


def test_on_the_settled_pump_a_less_blocked_edge_opens_the_relief_less_or_not_at_all():
    """The README: on the settled dead-head pump the number of openings is sensitive to
    the blocked share: the paper's 25 N with 85 % blocked climbs and slips without opening
    the relief valve; with 90 % it opens it twice, for about 3 ms."""
    from dynamics.simulator import simulate_batch

    less, more = simulate_batch([_jam(0.5, obstruction=0.85), _jam(0.5, obstruction=0.9)])
    for tr in (less, more):
        assert len(_slips(tr, 0.5, 1.1)) >= 5
        assert np.all(np.abs(tr["p_out"][tr.t > 1.4] - 160e5) < 5e5)
    assert not _relief_open(less).any()
    spans = _open_spans(more)
    assert len(spans) == 2 and all(0.002 < d < 0.005 for _, d in spans)


def test_on_the_settled_pump_a_fully_blocked_edge_holds_the_relief_open_until_the_jam_clears():
    """The README: with the whole edge blocked (99 % or more) the relief valve stays open
    from the first slip until the jam clears: nothing destrokes the pump."""
    from dynamics.simulator import simulate_batch

    for tr in simulate_batch([_jam(0.5, obstruction=0.99), _jam(0.5, obstruction=1.0)]):
        spans = _open_spans(tr)
        assert len(spans) == 1 and 0.5 < spans[0][0] < 0.56 and spans[0][0] + spans[0][1] > 1.09
        assert np.all(np.abs(tr["p_out"][tr.t > 1.4] - 160e5) < 5e5)


def test_a_large_jam_holds_the_relief_open_until_it_clears():
    from dynamics.simulator import simulate

    tr = simulate(_jam(0.2, force=40.0))
    t = tr.t
    relief = _relief_open(tr)
    assert relief[(t > 0.3) & (t < 0.75)].mean() > 0.9  # 40 N needs 100 bar: above cracking
    assert not relief[t > 0.9].any()
    assert np.all(np.abs(tr["p_out"][t > 1.4] - 160e5) < 5e5)


def test_each_component_of_a_jam_alone_at_the_rated_load():
    """The README: a pure stiction jam (no obstruction) holds the steady rated pressure
    within 0.5 bar and shows as stick-slip once the load steps; a pure obstruction (no
    friction) raises the steady pressure, by about 9 bar with the whole edge blocked, the
    swash on its stop (168.6 bar), 3.2 bar with half of it."""
    from dynamics.simulator import simulate_batch

    def rated(fault, opening=None):
        data = {"base": "rated", "duration": 2.0, "faults": [fault] if fault else []}
        if opening:
            data["load_opening"] = opening
        return scenarios.from_dict(data).case()

    step = {"kind": "step", "at": 1.2, "before": 1.0, "after": 0.5}
    stiction = {"kind": "jamming", "onset": 0.5, "duration": 1.5, "value": 25.0}
    healthy, stuck, stuck_step, healthy_step, blocked, half = simulate_batch([
        rated(None), rated(stiction), rated(stiction, step), rated(None, step),
        rated({"kind": "jamming", "onset": 0.5, "duration": 1.5, "value": 0.0, "obstruction": 1.0}),
        rated({"kind": "jamming", "onset": 0.5, "duration": 1.5, "value": 0.0, "obstruction": 0.5})])
    steady = (healthy.t > 0.6) & (healthy.t < 1.2)
    assert np.abs(stuck["p_out"][steady] - healthy["p_out"][steady]).max() < 0.5e5
    after = (healthy.t > 1.2) & (healthy.t < 1.9)
    assert np.abs(stuck_step["p_out"][after] - healthy_step["p_out"][after]).max() > 20e5  # it cannot follow
    assert len(_slips(stuck_step, 1.2, 1.9)) >= 2
    assert blocked["p_out"][-1] == pytest.approx(168.6e5, abs=0.2e5)
    assert half["p_out"][-1] - healthy["p_out"][-1] == pytest.approx(3.2e5, abs=0.2e5)
