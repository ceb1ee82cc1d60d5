"""Each fault kind moves the physics the way it should (simulated)."""

import numpy as np
import pytest

from dynamics import signals as sg
from dynamics.layout import S, parameter_vector
from dynamics.compiled import tolerances
from dynamics.equilibrium import steady_states
from dynamics.simulator import Case, simulate_batch
from faults import PHYSICAL, FaultEvent
from pump_env import scenarios

A_SENSE = 4e-6  # compensator.sensing_area [m^2]


def _case_with(events, opening=1.0):
    mods = {}
    for ev in events:
        for k, v in ev.modulations().items():
            mods[k] = mods[k] + v if k in mods else v
    return Case(duration=0.3, modulations=mods,
                inputs={"load_circuit.opening": sg.constant(opening)})


@pytest.mark.parametrize("kind, gap0", [("slipper-wear", 7.9e-6), ("piston-wear", 10e-6)])
def test_case_drain_grows_with_the_cube_of_the_gap(kind, gap0):
    spec = PHYSICAL[kind]
    severities = [0.0, 0.5, 1.0]
    # at 80 % flow, so the compensator keeps the pressure and only the gap changes
    runs = simulate_batch([_case_with([FaultEvent(kind, severity=s)], 0.8) for s in severities])
    q = np.array([r["q_case"][-1] for r in runs])
    gaps = np.array([spec.healthy + s * (spec.at_full - spec.healthy) for s in severities])
    cube = (gaps / gap0) ** 3 - 1.0
    # case drain = other leaks + this gap's leak x (gap/gap0)^3: increments scale as the
    # cube, a little less because the larger drain flow raises the case back-pressure
    # (a linear law would give (g2 - g0)/(g1 - g0) = 2 here)
    ratio = (q[2] - q[0]) / (q[1] - q[0])
    assert ratio == pytest.approx(cube[2] / cube[1], rel=0.08)
    assert ratio > 1.2 * (gaps[2] - gaps[0]) / (gaps[1] - gaps[0])
    assert q[2] > 1.5 * q[0]
    # the compensator absorbs the extra leakage by stroking further; its spring chamber is
    # vented to the case, so it holds outlet-minus-case pressure: the higher case pressure
    # of a worn pump lifts the outlet pressure with it
    held = [r["p_out"][-1] - r["p_case"][-1] for r in runs]
    assert max(held) - min(held) < 1e5
    assert runs[2]["p_case"][-1] - runs[0]["p_case"][-1] > 0.5e5
    assert runs[2]["swash_angle"][-1] > runs[0]["swash_angle"][-1]


def test_a_worn_pump_cannot_hold_the_rated_point():
    """At rated flow the swash has 3 % stroke in reserve: fully worn slippers leak more
    than that, the swash reaches its stop and the pressure falls (flow-limited pump)."""
    new, worn = simulate_batch([_case_with([]), _case_with([FaultEvent("slipper-wear", severity=1.0)])])
    assert worn["swash_angle"][-1] > np.radians(15.45)
    assert new["p_out"][-1] - worn["p_out"][-1] > 2e5


def _jam_case(force):
    data = scenarios.builtin("paper-jamming-healthy").model_dump()
    data.pop("base", None)
    data["faults"] = [{"kind": "jamming", "onset": 0.2, "duration": 0.6, "value": force}]
    return scenarios.from_dict(data).case()


def test_jam_pressure_excursion_grows_with_the_jam_and_a_large_one_holds_the_relief_open():
    """Jams caught at rated flow before the closure: the open-loop climb before the spool
    breaks free grows with the breakaway force (plus the spring's share of the travel);
    every one pushes the closure spike, a few bar under cracking when healthy, into the
    relief valve, and 40 N (100 bar) keeps it there."""
    forces = [5.0, 10.0, 20.0, 40.0]
    runs = simulate_batch([_jam_case(f) for f in forces])
    climbs = []
    for force, tr in zip(forces, runs):
        t, p, x = tr.t, tr["p_out"], tr["x_spool"]
        i0 = np.searchsorted(t, 0.25)  # caught at rated flow, the closure makes it show
        window = (t >= 0.2) & (t < 0.8)
        moved = np.flatnonzero(np.abs(x[i0:] - x[i0]) > 10e-6)
        assert (tr["q_relief"][window] > 1e-7).any()
        if force <= 20.0:
            climb = p[moved[0] + i0] - p[i0]
            assert climb * A_SENSE == pytest.approx(force, rel=0.4)  # pilot force beats the jam
            climbs.append(climb)
        else:
            assert (tr["q_relief"][(t > 0.3) & (t < 0.75)] > 1e-7).mean() > 0.9
    assert np.all(np.diff(climbs) > 0)


def test_erosion_moves_the_static_characteristic_by_a_few_bar_at_most():
    worn = {f"compensator.edge_{e}.radius": 50e-6 for e in ("supply", "feed", "return")}
    rtol, atol = tolerances(1e-8)
    for opening in (1.0, 0.5, 0.1):
        p_new, p_worn = (
            steady_states(parameter_vector(over)[None],
                          np.array([[s(0.0) for s in Case(duration=1.0, inputs={
                              "load_circuit.opening": sg.constant(opening)}).channel_signals()]]),
                          rtol, atol)[0][S.outlet_pressure]
            for over in ({}, worn))
        assert abs(p_worn - p_new) < 3e5
