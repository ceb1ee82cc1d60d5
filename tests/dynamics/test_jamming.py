"""Jamming (seed paper, section 3.2.2 (a), figure 13) with a clean spool that does not hunt.

A jam is friction only: it holds the spool where it is. A jam that catches a pump at
rest at a steady load therefore shows little until the load changes; one that catches
the spool at rated flow before the loading valve closes leaves the pump open loop, the
pressure climbs until the pilot force beats the breakaway force, and the story is the
same whatever the onset.
"""

import numpy as np
import pytest

from pump_env import scenarios

A_SENSE = 4e-6  # compensator.sensing_area [m^2]


def _relief_open(tr):
    return tr["q_relief"] > 1e-7


def _jam(onset, force=25.0, duration=0.6):
    data = scenarios.builtin("paper-jamming-healthy").model_dump()
    data.pop("base", None)
    data["faults"] = [{"kind": "jamming", "onset": onset, "duration": duration, "value": force}]
    return scenarios.from_dict(data).case()


def test_healthy_cycle_regulates_without_relief(builtin_run):
    tr = builtin_run("paper-jamming-healthy")
    assert tr.ok
    assert not _relief_open(tr).any()
    t, p = tr.t, tr["p_out"]
    assert p[(t > 0.25) & (t < 0.3)].max() > 180e5  # pressure spike at closure
    assert tr["swash_angle"][(t > 0.3) & (t < 0.4)].min() < np.radians(0.5)  # destroked
    settled = (t > 1.4)
    assert np.all(np.abs(p[settled] - 160e5) < 5e5)  # back to regulation after reopening


def test_a_jam_on_a_nearly_settled_pump_holds_the_spool_and_never_slips(builtin_run):
    """Caught at dead head, the spool stays where the last of the closure transient left
    it: the pump drifts open loop toward the frozen valve's own equilibrium, which is
    short of the 62 bar the pilot force needs to break a 25 N jam."""
    jam, healthy = builtin_run("paper-jamming"), builtin_run("paper-jamming-healthy")
    t = jam.t
    window = (t >= 0.5) & (t < 1.1)
    assert np.ptp(jam["x_spool"][window]) < 1e-6  # stuck, never slips
    assert np.ptp(jam["p_out"][window]) < 25.0 / A_SENSE
    rise = (jam["p_out"] - healthy["p_out"])[window].max()
    assert 34.5e5 < rise < 35.5e5  # the README: "35 bar above the healthy run at the paper's 0.5 s onset"
    assert not _relief_open(jam).any()
    after = t > 1.4
    assert np.all(np.abs(jam["p_out"][after] - 160e5) < 5e5)


def test_over_the_papers_onset_window_a_jam_on_the_dead_head_pump_never_slips(builtin_run):
    """Onsets 0.49..0.53 s (the issue's 40 ms window): the spool is caught at different
    points of the decaying closure transient, so the open-loop drift differs (the README:
    "from 2 to 39 bar"), but it never reaches the breakaway's 62 bar: no slip, no relief."""
    from dynamics.simulator import simulate_batch

    onsets = (0.49, 0.50, 0.51, 0.52, 0.53)
    healthy, runs = builtin_run("paper-jamming-healthy"), simulate_batch([_jam(o) for o in onsets])
    t = healthy.t
    ringing = np.abs(healthy["p_out"] - healthy["p_out"][np.searchsorted(t, 1.0)])[(t >= 0.48) & (t <= 0.53)]
    assert 1.0e5 < ringing.max() < 2.0e5  # "still rings by about ±1.5 bar at 0.5 s"
    rises = []
    for onset, tr in zip(onsets, runs):
        assert tr.ok
        window = (tr.t >= onset) & (tr.t < onset + 0.6)
        assert np.ptp(tr["x_spool"][window]) < 1e-6  # stuck, never slips
        assert not _relief_open(tr).any()
        rises.append((tr["p_out"] - healthy["p_out"])[window].max())
    rises = np.array(rises) / 1e5
    assert rises.max() < 25.0 / A_SENSE / 1e5
    assert 1.5 < rises.min() < 2.5 and 38.5 < rises.max() < 39.5  # "from 2 to 39 bar"
    assert 34.5 < rises[1] < 35.5  # "35 bar above the healthy run at the paper's 0.5 s onset"


@pytest.mark.parametrize("force", [25.0])
def test_a_jam_caught_before_the_closure_tells_the_same_story_at_every_onset(force):
    from dynamics.simulator import simulate_batch

    onsets = (0.20, 0.21, 0.22, 0.23, 0.24)
    runs = simulate_batch([_jam(o, force) for o in onsets])
    for onset, tr in zip(onsets, runs):
        assert tr.ok
        t, p, x = tr.t, tr["p_out"], tr["x_spool"]
        i0 = np.searchsorted(t, 0.25)
        moved = np.flatnonzero(np.abs(x[i0:] - x[i0]) > 10e-6)[0] + i0
        # open loop: the pressure climbs until the pilot force beats the jam
        climb = p[moved] - p[i0]
        assert climb * A_SENSE == pytest.approx(force, rel=0.25)
        assert 0.25 < t[moved] < 0.26
        relief = _relief_open(tr)
        assert relief[(t > 0.25) & (t < 0.27)].any()  # the relief valve opens, briefly
        assert 0.0 < relief.sum() / 1000.0 < 0.02
        assert not relief[t > 0.3].any()
    peaks = [tr["p_out"].max() for tr in runs]
    assert np.ptp(peaks) < 0.5e5  # the same story: it does not depend on the onset


def test_a_large_jam_holds_the_relief_open_until_it_clears():
    from dynamics.simulator import simulate

    tr = simulate(_jam(0.2, force=40.0))
    t = tr.t
    relief = _relief_open(tr)
    assert relief[(t > 0.3) & (t < 0.75)].mean() > 0.9  # 40 N needs 100 bar: above cracking
    assert not relief[t > 0.9].any()
    assert np.all(np.abs(tr["p_out"][t > 1.4] - 160e5) < 5e5)
