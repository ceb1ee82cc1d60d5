"""The second physics set: laws new to it, the regulation loop at every flow, the healthy
pump that settles, erosion moving the characteristic down, the case drain and temperature."""

import math

import numpy as np
import pytest

from dynamics import signals as sg
from dynamics.blocks import case_volume, relief_valve
from dynamics.fluid import density_at, kinematic_viscosity
from dynamics.layout import PARAMETER_SPECS, S
from dynamics.linear import WORN_EDGES, operating_point
from dynamics.laws.friction import karnopp_friction, spool_friction
from dynamics.laws.orifice import metering_edge_flow, notched_edge
from dynamics.simulator import Case, simulate, simulate_batch
from faults import FaultEvent, FaultSet

LPM, BAR = 6e4, 1e-5


def _d(name):
    return PARAMETER_SPECS[name].default


# --- laws -------------------------------------------------------------------------------

def test_walther_viscosity_through_its_two_points_and_density():
    nu = lambda t: kinematic_viscosity(t, 14.5e-6, 3.6e-6) * 1e6  # noqa: E731
    assert nu(40.0) == pytest.approx(14.5, rel=1e-9)
    assert nu(100.0) == pytest.approx(3.6, rel=1e-9)
    assert nu(60.0) == pytest.approx(8.2, abs=0.05)  # the classic 60 degC figure
    assert 2000.0 < nu(-40.0) < 2600.0
    assert all(nu(a) > nu(b) for a, b in zip(range(-40, 135, 5), range(-35, 140, 5)))
    assert density_at(60.0, 813.0, 7e-4) == 813.0
    assert density_at(100.0, 813.0, 7e-4) == pytest.approx(813.0 * (1 - 0.028))


def test_clean_spool_friction_is_smooth_and_a_jam_adds_stiction_continuously():
    fc, vc = 0.1, 5e-3
    args = (4e-3, fc, vc)
    jam = (0.5, 1e-3, 1e-4, 1e-4)
    # clean: odd, monotone, finite slope at rest, no force at rest whatever is applied
    v = np.linspace(-0.05, 0.05, 201)
    f = np.array([spool_friction(x, 3.0, *args, 0.0, *jam) for x in v])
    assert np.all(np.diff(f) > 0) and f[100] == 0.0
    assert f == pytest.approx(-f[::-1])
    # a jam of F holds up to F at rest; the law is continuous as the jam vanishes
    assert spool_friction(0.0, 20.0, *args, 25.0, *jam) == pytest.approx(20.0)
    assert spool_friction(0.0, 30.0, *args, 25.0, *jam) == pytest.approx(25.0)
    for vel in (0.0, 2e-4, 1e-2):
        small = spool_friction(vel, 3.0, *args, 1e-9, *jam)
        assert small == pytest.approx(spool_friction(vel, 3.0, *args, 0.0, *jam), abs=1e-8)
    # sliding fast, the jam drops to its kinetic share (0.5 x 25 N) on top of the clean drag
    assert spool_friction(0.05, 0.0, *args, 25.0, *jam) == pytest.approx(12.5 + fc * math.tanh(10), rel=1e-6)
    # Karnopp blend is continuous across the stick band edges
    vs = np.linspace(0.5e-4, 2.5e-4, 2001)
    k = np.array([karnopp_friction(x, 10.0, 4e-3, 25.0, 12.5, 1e-3, 1e-4, 1e-4) for x in vs])
    assert np.abs(np.diff(k)).max() < 0.1


def test_metering_land_is_what_the_rounding_leaves():
    c, w, mu, rho = 4e-6, 4e-3, 6.65e-3, 813.0
    q = lambda x, r: metering_edge_flow(x, w, c, r, 100e5, 0.62, 150.0, rho, mu)  # noqa: E731
    # in overlap the land left after the rounding, -x - r, is in series with the edge
    from dynamics.laws.orifice import critical_pressure, orifice_flow
    q_edge = orifice_flow(0.62, w * c, 100e5, rho, critical_pressure(150.0, mu, rho, 0.62, 2 * c))
    q_land = w * c ** 3 * 100e5 / (12 * mu * (40e-6 - 2.5e-6))
    assert q(-40e-6, 2.5e-6) == pytest.approx(q_edge / (1 + q_edge / q_land), rel=1e-9)
    # a 50 um edge has no land left at 30 um of overlap: the plain clearance orifice
    r = 50e-6
    assert q(-30e-6, r) > 5 * q(-30e-6, 2.5e-6)
    # continuous where the land begins (x = -r)
    assert q(-r - 1e-9, r) == pytest.approx(q(-r + 1e-9, r), rel=1e-3)
    # notches open first, the annulus past the notch length
    qn, fn = notched_edge(20e-6, w, 1e-3, 120e-6, c, 2.5e-6, 50e5, 0.62, 150.0, rho, mu, math.cos(1.2))
    qa, fa = notched_edge(200e-6, w, 1e-3, 120e-6, c, 2.5e-6, 50e5, 0.62, 150.0, rho, mu, math.cos(1.2))
    assert qa > 4 * qn > 0 and fa > fn > 0


def test_relief_poppet_forces_and_seat_flow():
    d, cone = _d("relief.seat_diameter"), _d("relief.cone_angle")
    preload = _d("relief.spring.preload")
    ratio, pop = _d("relief.pop_area_ratio"), _d("relief.pop_lift")
    seated = relief_valve.pressure_force(230e5, 0.0, d, ratio, pop)
    assert seated == pytest.approx(preload, rel=1e-9)  # cracks at 230 bar
    # lifted, the skirt adds the pop area: held open down to about 230/(1 + ratio)
    lifted = relief_valve.pressure_force(230e5 / (1 + ratio), 2 * pop, d, ratio, pop)
    assert lifted == pytest.approx(preload, rel=1e-9)
    sin_cone, cos_cone = relief_valve.sine(cone), relief_valve.cosine(cone)
    assert (sin_cone, cos_cone) == pytest.approx((math.sin(cone), math.cos(cone)), rel=1e-15)
    assert relief_valve.seat_area(-1e-6, d, sin_cone) == 0.0
    assert relief_valve.seat_area(1e-4, d, sin_cone) == pytest.approx(math.pi * d * 1e-4 * math.sin(cone))
    # flow force closes, the share the skirt leaves of 2 Cd A dp cos(alpha)
    a = relief_valve.seat_area(1e-4, d, sin_cone)
    assert relief_valve.flow_force(230e5, a, 0.7, cos_cone, 0.1) == pytest.approx(0.1 * 2 * 0.7 * a * 230e5 * math.cos(cone))


def _relief_ramp(rate_up, peak=245e5):
    """Outlet pressure forced up and down across cracking by closing the loading valve on a
    pump held at full stroke (compensator spring preload raised out of the way)."""
    case = Case(duration=1.2, output_rate=5000,
                inputs={"load_circuit.opening": sg.points([(0.0, 1.0), (0.3, 0.0), (0.6, 0.0), (1.0, 1.0)])},
                parameters={"compensator.spring.preload": 140.0})
    return simulate(case)


def test_relief_valve_opens_at_cracking_and_reseats_a_few_percent_lower():
    tr = _relief_ramp(1.0)
    assert tr.ok
    t, p, lift = tr.t, tr["p_out"], tr["relief_lift"]
    opened = np.flatnonzero(lift > 1e-6)
    assert opened.size
    crack, reseat = p[opened[0]], p[opened[-1]]
    rising = t < t[opened[0]]
    assert p[rising].max() > 229e5 and np.all(lift[rising & (p < 229.5e5)] < 1e-6)  # shut below
    assert 230e5 <= crack < 235e5  # lifts at cracking (within the poppet's lag on a steep rise)
    assert 0.9 * 230e5 < reseat < 0.985 * 230e5  # hysteresis (pop action)
    # a few bar of override while it passes the pump's flow
    assert p[(t > 0.35) & (t < 0.6)].max() < 240e5
    assert tr["q_relief"].max() > 20e-3 / 60


def test_case_drain_law():
    mu, rho = 6.65e-3, 813.0
    args = [_d(f"case.drain.{n}") for n in ("return_pressure", "check.cracking", "check.transition",
                                            "check.area", "check.discharge_coefficient",
                                            "filter.permeance", "line.length", "line.diameter")]
    q = lambda p, m=mu: case_volume.drain_flow(p, *args, m, rho) * LPM  # noqa: E731
    assert q(2.0e5) == pytest.approx(0.63, rel=0.03)
    p2 = next(p for p in np.arange(2.0e5, 5e5, 500.0) if q(p) >= 2.0)
    assert 2.7e5 < p2 < 3.3e5  # about 3 bar at 2 L/min
    assert q(1.0e5) < 1e-3  # check valve shut below cracking, no reverse flow
    assert q(-1e5) >= 0.0
    # the filter is laminar: at twice the viscosity, the drop above cracking doubles
    assert q(1.6e5 + 2 * 0.4e5, 2 * mu) == pytest.approx(q(2.0e5), rel=0.05)
    pressures = np.linspace(0.5e5, 6e5, 500)
    assert np.all(np.diff([q(x) for x in pressures]) >= 0)


# --- the assembled pump -----------------------------------------------------------------

OPENINGS = (1.0, 0.9, 0.7, 0.5, 0.3, 0.15, 0.05, 0.0)


@pytest.fixture(scope="module")
def regulation():
    return [(operating_point(o), operating_point(o, WORN_EDGES)) for o in OPENINGS]


def test_regulation_loop_is_damped_at_every_flow_and_erosion_barely_moves_it(regulation):
    for new, worn in regulation:
        assert new.damping > 0.085 and worn.damping > 0.085
        assert new.frequency == pytest.approx(worn.frequency, rel=0.10)
        assert new.damping == pytest.approx(worn.damping, rel=0.10)
        # worn edges: the static characteristic 2 +/- 0.5 bar lower at every flow
        assert -2.5e5 < worn.outlet_pressure - new.outlet_pressure < -1.5e5
    flows = [new.delivered_flow for new, _ in regulation]
    pressures = [new.outlet_pressure for new, _ in regulation]
    assert flows[0] == pytest.approx(27.17 / LPM, rel=0.01)
    assert np.all(np.diff(pressures) > 0) and pressures[-1] - pressures[0] < 4e5  # a small droop


def test_erosion_drift_per_flow_bin_on_the_papers_sweep(builtin_run):
    new, worn = builtin_run("paper-erosion-new"), builtin_run("paper-erosion-worn")
    assert new.ok and worn.ok
    t = new.t
    # quasi-static samples: no pulse within the last 0.3 s (the pulses start at 0.5 s, every 2 s)
    since_pulse = np.mod(t - 0.5, 2.0)
    quiet = (since_pulse > 0.55) & (t > 1.0)
    flow = new["q_out"] * LPM
    for lo in range(3, 24, 3):
        sel = quiet & (flow >= lo) & (flow < lo + 3)
        assert sel.sum() > 50, lo
        drift = np.mean(worn["p_out"][sel] - new["p_out"][sel])
        assert -2.5e5 < drift < -1.5e5, (lo, drift)


def test_healthy_pump_settles_after_the_closure_and_after_a_step(builtin_run):
    tr = builtin_run("paper-jamming-healthy")
    t, p = tr.t, tr["p_out"]
    assert np.ptp(p[(t >= 0.80) & (t <= 1.2)]) < 0.3e5
    assert not (tr["q_relief"] > 1e-7).any()
    step = simulate(Case(duration=1.2, inputs={"load_circuit.opening": sg.step(0.2, 1.0, 0.3)}))
    assert step.ok
    late = step.t >= 1.0
    assert np.ptp(step["p_out"][late]) < 0.2e5
    assert np.ptp(step["p_out"][step.t > 0.2]) > 1e5  # there was a transient to settle


def _rated(temperature=60.0, events=()):
    return Case(duration=0.3, modulations=FaultSet(list(events)).modulations(),
                inputs={"fluid.temperature": sg.constant(temperature)})


def test_case_drain_with_temperature_and_full_slipper_wear():
    cold, warm, hot, worn = simulate_batch([_rated(40.0), _rated(60.0), _rated(100.0),
                                            _rated(60.0, [FaultEvent("slipper-wear", severity=1.0)])])
    q = {k: tr["q_case"][-1] for k, tr in (("cold", cold), ("warm", warm), ("hot", hot))}
    assert q["warm"] * LPM == pytest.approx(0.63, abs=0.03)
    assert q["hot"] / q["cold"] > 1.5
    assert q["cold"] < q["warm"] < q["hot"]
    assert 2.5e5 <= worn["p_case"][-1] <= 3.5e5
    assert worn["oil_temperature"][-1] == 60.0 and hot["oil_temperature"][-1] == 100.0
    assert hot["viscosity"][-1] < warm["viscosity"][-1] < cold["viscosity"][-1]
    assert all(tr.ok for tr in (cold, warm, hot, worn))
    assert warm["p_out"][-1] == pytest.approx(160e5, abs=2e5)
    assert S.relief_lift >= 0  # the relief poppet is part of the state
