"""The paper's qualitative jamming behaviour (section 3.2.2 (a), figure 13)."""

import numpy as np

JAM_START, JAM_END = 0.5, 1.1


def _relief_open(tr):
    return tr["q_relief"] > 1e-7


def test_healthy_cycle_regulates_without_relief(builtin_run):
    tr = builtin_run("paper-jamming-healthy")
    assert tr.ok
    assert not _relief_open(tr).any()
    t, p = tr.t, tr["p_out"]
    assert p[(t > 0.25) & (t < 0.3)].max() > 180e5  # pressure spike at closure
    assert tr["swash_angle"][(t > 0.3) & (t < 0.4)].min() < np.radians(0.5)  # destroked
    settled = (t > 1.4)
    assert np.all(np.abs(p[settled] - 160e5) < 5e5)  # back to regulation after reopening


def test_jam_runs_open_loop_sticks_slips_and_opens_the_relief(builtin_run):
    jam, healthy = builtin_run("paper-jamming"), builtin_run("paper-jamming-healthy")
    assert jam.ok
    t, p = jam.t, jam["p_out"]
    window = (t >= JAM_START) & (t < JAM_END)
    # the same run until the jam starts (to integration accuracy: the jam's breakpoint
    # shortens the step that reaches it)
    before = t < JAM_START
    assert np.abs(jam["p_out"][before] - healthy["p_out"][before]).max() < 0.05e5
    # stuck within 2 ms, the spool holds while the pump runs open loop and the pressure
    # climbs, until the pilot force beats the extra 25 N (25 N / 4 mm^2 = 62 bar)
    x = jam["x_spool"]
    i0 = np.searchsorted(t, JAM_START + 0.002)
    moved = np.flatnonzero(np.abs(x[i0:] - x[i0]) > 10e-6)[0] + i0
    assert t[moved] - JAM_START > 0.02
    assert p[moved] - p[i0] > 40e5
    assert p[i0:moved].argmax() >= moved - i0 - 2  # the climb peaks where the spool lets go
    # stick-slip: the spool is mostly stuck, with several distinct slips
    dx = np.abs(np.diff(x[window]))
    stuck = dx < 1e-7
    assert stuck.mean() > 0.8
    slips = np.count_nonzero(np.diff(stuck.astype(int)) == -1)
    assert slips >= 2
    # far larger pressure excursions than the healthy pump in the same window
    assert p[window].max() - healthy["p_out"][window].max() > 30e5
    # brief relief openings, only while jammed
    relief = _relief_open(jam)
    assert relief[window].any()
    assert not relief[~((t >= JAM_START) & (t < JAM_END + 0.05))].any()
    open_time = relief.sum() / 1000.0  # output at 1 kHz
    assert 0.001 < open_time < 0.1  # a few tens of ms at most


def test_regulation_is_normal_after_the_jam_clears(builtin_run):
    jam, healthy = builtin_run("paper-jamming"), builtin_run("paper-jamming-healthy")
    t = jam.t
    after = t > 1.4
    assert np.all(np.abs(jam["p_out"][after] - 160e5) < 5e5)
    # the reopening at 1.25 s gets the healthy response: same dip depth (10 %) and the
    # same recovery time to within 5 bar of 160 bar (10 ms)
    dip = (t > 1.25) & (t < 1.4)

    def response(tr):
        p = tr["p_out"][dip]
        recovered = t[dip][np.flatnonzero(np.abs(p - 160e5) < 5e5)]
        return 160e5 - p.min(), recovered[recovered > t[dip][np.argmin(p)]][0]

    depth_jam, back_jam = response(jam)
    depth_ok, back_ok = response(healthy)
    assert depth_ok > 20e5
    assert abs(depth_jam - depth_ok) < 0.1 * depth_ok
    assert abs(back_jam - back_ok) < 0.01
