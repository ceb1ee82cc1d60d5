"""Piston fidelity: kinematics against closed forms, the rated point against the
mean-value model, the ripple at the port behind the outlet line, a volume balance per
chamber, and a worn slipper's shaft-frequency line."""

import inspect
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from dynamics import fluid
from dynamics import signals as sg
from dynamics.blocks import piston_chamber
from dynamics.blocks.shaft import RATED_SPEED
from dynamics.compiled import compiled_model, tolerances
from dynamics.fidelity import run_in
from dynamics.layout import N_SIGNALS, piston_layout
from dynamics.pump import build_pump
from dynamics.simulator import Case, input_tables, simulate
from tests.helpers import ROOT

F_SHAFT = RATED_SPEED / (2 * math.pi)  # 76.67 Hz
#: 10 whole revolutions at rated speed: cycle averages over them.
TEN_REVOLUTIONS = 10.0 / F_SHAFT


def _last_revolutions(run) -> np.ndarray:
    """The samples of a run's last ten revolutions (a mask)."""
    return run.t >= run.t[-1] - TEN_REVOLUTIONS


def _line(x: np.ndarray, frequency: float, rate: float = 50_000.0) -> float:
    """Amplitude of ``x``'s spectral line nearest ``frequency`` [Hz] (units of ``x``)."""
    freq = np.fft.rfftfreq(x.size, 1 / rate)
    spectrum = 2 * np.abs(np.fft.rfft(x - x.mean())) / x.size
    return float(spectrum[np.argmin(np.abs(freq - frequency))])


def _closed_form_ripple(n: int) -> float:
    """Peak-to-peak over mean of the kinematic flow of n pistons (Ivantysyn & Ivantysynova,
    *Hydrostatic Pumps and Motors*, 2001, ch. 3): the delivering pistons' sin φ summed."""
    if n % 2:
        return math.pi / (2 * n) * math.tan(math.pi / (4 * n))
    return math.pi / n * math.tan(math.pi / (2 * n))


@pytest.mark.parametrize("n", range(5, 14))
def test_kinematic_flow_ripple_matches_the_closed_form_for_odd_and_even_counts(n):
    """The geometric flow of the chambers as the assembly phases them: ripple 2N per
    revolution for odd N (the delivering set changes at every half pitch), N for even,
    with the closed-form peak-to-peak."""
    lay = piston_layout(n)
    spec = lay.parameter_specs
    area = 0.25 * math.pi * spec["piston_bank.piston_diameter"].default ** 2
    theta = np.linspace(0.0, 2 * math.pi, 4096, endpoint=False)
    q = np.zeros(theta.size)
    for k in range(1, n + 1):
        phase = spec[f"piston_{k}.phase"].default
        for i, th in enumerate(theta):
            phi = (th + phase) % (2 * math.pi)
            _, swept, _ = piston_chamber.kinematics(phi, RATED_SPEED, 0.26, 0.0, area,
                                                 spec["piston_bank.pitch_radius"].default,
                                                 spec["piston_bank.dead_volume"].default,
                                                 math.tan(spec["swashplate.max_angle"].default))
            if phi > math.pi:
                q[i] -= swept
    mean = n * area * 2 * spec["piston_bank.pitch_radius"].default * math.tan(0.26) * F_SHAFT
    assert q.mean() == pytest.approx(mean, rel=1e-6)  # the mean-value model's geometric flow
    assert np.ptp(q) / q.mean() == pytest.approx(_closed_form_ripple(n), rel=2e-3)
    harmonics = np.abs(np.fft.rfft(q - q.mean()))
    assert int(np.argmax(harmonics)) == (2 * n if n % 2 else n)


@pytest.fixture(scope="module")
def rated():
    piston = simulate(Case(duration=0.2, output_rate=50_000.0, pistons=9))
    mean = simulate(Case(duration=0.2, output_rate=50_000.0))
    assert piston.ok and mean.ok
    return piston, mean


@pytest.mark.slow
def test_rated_point_cycle_averages_equal_the_mean_value_model(rated):
    piston, mean = rated
    last = piston.t >= piston.t[-1] - TEN_REVOLUTIONS
    for name, tol in (("p_out", 1.5e5), ("q_out", 0.01 * mean["q_out"][-1])):
        assert abs(piston[name][last].mean() - mean[name][last].mean()) < tol, name
    # and it carries the piston ripple the mean-value model has not. The geometric flow's
    # line is the kinematic one, 2 N f for odd N; the outlet pressure's is the pumping
    # frequency N f: each chamber's pre-compression through its groove draws a pulse of
    # back-flow from the outlet once per revolution.
    freq = np.fft.rfftfreq(int(last.sum()), 1 / 50_000.0)

    def main_line(x):
        return freq[np.argmax(np.abs(np.fft.rfft(x - x.mean())))]

    assert main_line(piston["q_geometric"][last]) == pytest.approx(18 * F_SHAFT, rel=0.02)
    assert main_line(piston["p_out"][last]) == pytest.approx(9 * F_SHAFT, rel=0.02)
    assert np.ptp(piston["p_out"][last]) > 0.1e5 and np.ptp(mean["p_out"][last]) < 0.01e5


def test_the_outlet_line_puts_a_few_percent_of_ripple_at_the_port(rated):
    """README: the outlet line's inertance leaves the port's 50 cm³ gallery to take the
    pumping ripple: 3.9 % peak-to-peak at rated, lines at N·f, 2N·f and 3N·f falling, the
    spool still (its damping orifice). A line too short to isolate the circuit (1 cm)
    puts the whole 400 cm³ behind the port at N·f, whose line falls under a tenth (its
    own mode, near 2.8 kHz, then rings on 4N·f instead); a long one (3 m) leaves the
    gallery alone against the ripple, 2 to 3 % without the default line's mode (about
    520 Hz) near N·f."""
    piston, _ = rated
    last = _last_revolutions(piston)
    p_out = piston["p_out"][last]
    assert 0.03 < np.ptp(p_out) / p_out.mean() < 0.05
    lines = [_line(p_out, k * 9 * F_SHAFT) for k in (1, 2, 3)]
    assert lines[0] > 4 * lines[1] and lines[1] > 1.5 * lines[2] > 0.1e5
    assert np.ptp(piston["x_spool"][last]) < 60e-6  # far from its 0.6 mm stop-to-stop hunt
    short, long_ = (simulate(Case(duration=0.2, output_rate=50_000.0, pistons=9, parameters={"line.length": length}))
                    for length in (0.01, 3.0))
    p_short, p_long = (run["p_out"][_last_revolutions(run)] for run in (short, long_))
    assert _line(p_short, 9 * F_SHAFT) < 0.1 * lines[0]
    assert 0.02 < np.ptp(p_long) / p_long.mean() < 0.03 and 0.3 * lines[0] < _line(p_long, 9 * F_SHAFT) < 0.7 * lines[0]


@pytest.mark.parametrize("oil", [-10.0, 100.0])
def test_the_rated_point_holds_in_cold_and_hot_oil(oil):
    """Over the oil's whole range the chambers fill and deliver as the mean-value bank
    does: cycle averages within the rated point's 1.5 bar and 1 %. (The port law's laminar
    smoothing is a fixed drop, ``port.transition_pressure``; derived from the viscosity, it
    grew to over 100 bar at 0 degC and the pump delivered about 1 bar.)"""
    inputs = {"fluid.temperature": sg.constant(oil)}
    piston = simulate(Case(duration=TEN_REVOLUTIONS + 0.01, output_rate=50_000.0, inputs=inputs, pistons=9))
    mean = simulate(Case(duration=TEN_REVOLUTIONS + 0.01, output_rate=50_000.0, inputs=inputs))
    assert piston.ok and mean.ok
    last = piston.t >= piston.t[-1] - TEN_REVOLUTIONS
    for name, tol in (("p_out", 1.5e5), ("q_out", 0.01 * mean["q_out"][-1])):
        assert abs(piston[name][last].mean() - mean[name][last].mean()) < tol, name


def test_the_readme_names_the_ports_smoothing_and_the_oil_temperatures_tested():
    smoothing = piston_layout(9).parameter_specs["piston_bank.port.transition_pressure"].default
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert smoothing == 1.25e5 and "in oil at -10, 60 and 100 °C" in readme and "a fixed 1.25 bar" in readme


def _chamber_flows(model, y, p, u, k):
    """Flows out of chamber k [m^3/s] (kidneys and gaps), its volume [m^3] and bulk
    modulus [Pa] at state y: the chamber's law evaluated with the graph's arguments."""
    lay = model.layout
    S, P = lay.S, lay.P
    rho, mu, sensitivity, _, _ = fluid.properties(u[lay.U.fluid_temperature], p[P.fluid_density],
                                                  p[P.fluid_expansion], p[P.fluid_walther_40],
                                                  p[P.fluid_walther_slope])
    known = {"pressure": y[getattr(S, f"piston_{k}_pressure")], "e_outlet": y[S.outlet_pressure],
             "e_inlet": 0.0, "e_case": y[S.case_pressure], "f_rotation": u[lay.U.shaft_speed],
             "x_rotation": y[S.shaft_angle], "f_swash": y[S.swashplate_rate],
             "x_swash": y[S.swashplate_angle], "rho": rho, "mu": mu, "mu_sensitivity": sensitivity}
    args = {}
    for name in inspect.signature(piston_chamber.chamber_laws.py_func).parameters:
        if name in known:
            args[name] = known[name]
        elif "__" in name:
            args[name] = p[getattr(P, name.replace("__", "_"))]
        else:
            args[name] = p[getattr(P, f"piston_{k}_{name}")]
    q_out, q_in, q_gap, *_ = piston_chamber.chamber_laws(**args)
    area = 0.25 * math.pi * args["piston_bank__piston_diameter"] ** 2
    phi = (args["x_rotation"] + args["phase"]) % (2 * math.pi)
    volume, _, _ = piston_chamber.kinematics(phi, args["f_rotation"], args["x_swash"], 0.0, area,
                                          args["piston_bank__pitch_radius"],
                                          args["piston_bank__dead_volume"], args["swashplate__tan_max_angle"])
    k_oil = fluid.effective_bulk_modulus(args["pressure"], args["fluid__bulk_modulus"],
                                         args["fluid__air_fraction"], args["fluid__polytropic_index"],
                                         args["fluid__atmospheric_pressure"], args["fluid__vapour_pressure"])
    return -(q_out + q_in + q_gap), volume, k_oil


@pytest.mark.slow
def test_volume_balance_of_every_chamber_over_a_revolution():
    """Along one integrated revolution, each chamber's outflow (kidneys and gaps) equals
    the volume its piston sweeps out plus what compressing its oil takes: the integrator's
    chamber pressures are consistent with the chamber's flows."""
    model = compiled_model(9)
    lay = model.layout
    case = Case(duration=1.0, pistons=9)
    params = lay.parameter_vector({})[None, :]
    u0 = np.array([[s(0.0) for s in case.channel_signals()]])
    rtol, atol = tolerances(1e-6, lay)
    y = run_in(model, [case], params, u0, rtol, atol, np.empty(1, dtype=np.int64))[0]
    held = input_tables([case])
    samples, states = 720, []
    dt = 1.0 / F_SHAFT / samples
    out = np.empty((1, 2, N_SIGNALS))
    stats = np.zeros((1, 4), dtype=np.int64)
    for _ in range(samples + 1):
        states.append(y.copy())
        y_next = np.empty((1, lay.n_states))
        model.integrate_batch(y[None, :].copy(), params, *held, np.array([[0.0, dt]]), rtol, atol,
                              np.inf, 10**6, out, stats, y_next, np.ones(1, dtype=np.bool_))
        assert stats[0, 0] == 0
        y = y_next[0]
    t = np.arange(samples + 1) * dt
    for k in range(1, 10):
        rows = [_chamber_flows(model, s, params[0], u0[0], k) for s in states]
        outflow, volume, k_oil = (np.array(c) for c in zip(*rows))
        pressure = np.array([s[getattr(lay.S, f"piston_{k}_pressure")] for s in states])
        compressed = np.sum(0.5 * (volume[1:] / k_oil[1:] + volume[:-1] / k_oil[:-1]) * np.diff(pressure))
        # out of the chamber = what the piston pushes out (-dV) - what its oil's compression takes
        imbalance = trapezoid(outflow, t) - (-(volume[-1] - volume[0]) - compressed)
        swept = np.ptp(volume)
        assert abs(imbalance) < 2e-3 * swept, k
        assert abs(compressed) > 1e-3 * swept or np.ptp(pressure) < 1e6  # not trivially met


@pytest.mark.slow
def test_one_worn_slipper_shows_a_line_at_the_shaft_frequency(rated):
    """A worn slipper on one piston leaks once per revolution, on its delivery half: the
    case drain and the outlet pressure gain a line at the shaft frequency, 76.7 Hz, which
    a healthy bank (identical pistons) and a uniformly worn one lack."""
    healthy, _ = rated
    one = simulate(Case(duration=0.2, output_rate=50_000.0, pistons=9,
                        parameters={"piston_1.slipper_wear": 10e-6}))
    uniform = simulate(Case(duration=0.2, output_rate=50_000.0, pistons=9,
                            parameters={"leakage.slipper.film": 7.9e-6 + 10e-6 / 9}))
    last = _last_revolutions(healthy)

    def line(tr, name):
        return _line(tr[name][last], F_SHAFT)

    for name in ("q_case", "p_out"):
        assert line(one, name) > 20 * line(healthy, name), name
        assert line(one, name) > 20 * line(uniform, name), name
    # but at the port it stays well below the pumping line, which the outlet line raised
    assert line(one, "p_out") < 0.2 * _line(one["p_out"][last], 9 * F_SHAFT)
    # the worn piston leaks more: the mean case drain rises
    assert one["q_case"][last].mean() > healthy["q_case"][last].mean() * 1.05


def test_piston_fidelity_refuses_counts_and_parameters_it_cannot_build():
    with pytest.raises(ValueError, match=r"pistons = 4: allowed 5 \.\. 13"):
        build_pump(4)
    with pytest.raises(ValueError, match=r"pistons = 14: piston fidelity allows 5 \.\. 13"):
        Case(duration=1.0, pistons=14).validate()
    with pytest.raises(ValueError, match=r"'piston_bank.count' = 7: this case resolves 9 pistons \(Case.pistons\)"):
        Case(duration=1.0, pistons=9, parameters={"piston_bank.count": 7}).validate()
    with pytest.raises(ValueError, match="unknown parameter 'piston_1.slipper_wear'"):
        Case(duration=1.0, parameters={"piston_1.slipper_wear": 1e-6}).validate()


def test_piston_fidelity_refuses_a_tolerance_too_loose_for_its_chambers():
    """Above MAX_RTOL the chamber pressures ring and the results go wrong (dynamics.fidelity);
    at MAX_RTOL the mean delivered flow of the paper's load cycle is within 0.3 % of the
    default tolerance's."""
    from dynamics.fidelity import MAX_RTOL
    from pump_env import scenarios
    from pump_env.envs.monitor import at_piston_fidelity

    case = at_piston_fidelity(scenarios.builtin("paper-jamming-healthy"), 9).case()
    with pytest.raises(ValueError, match=r"rtol = 0\.001: piston fidelity allows rtol up to 0\.0002"):
        simulate(case, rtol=1e-3)
    loose, default = simulate(case, rtol=MAX_RTOL), simulate(case)
    assert loose.ok and loose["q_out"].mean() == pytest.approx(default["q_out"].mean(), rel=3e-3)


def test_a_scenario_at_piston_fidelity_wears_one_piston_or_refuses_where_it_cannot():
    from pump_env import scenarios

    s = scenarios.from_dict({"duration": 0.3, "fidelity": "piston", "parameters": {"piston_bank.count": 7},
                             "faults": [{"kind": "slipper-wear", "piston": 3, "onset": 0.1, "severity": 1.0}]})
    case = s.case()
    assert case.pistons == 7 and list(case.modulations) == ["piston_3.slipper_wear"]
    assert case.modulations["piston_3.slipper_wear"](0.2) == pytest.approx(16e-6 - 7.9e-6)
    assert s.labels(np.array([0.05, 0.2]))["fault_class"].tolist() == [0, 6]  # one-piston leakage
    with pytest.raises(scenarios.ScenarioError, match="needs fidelity: piston"):
        scenarios.from_dict({"duration": 0.3, "faults": [{"kind": "piston-wear", "piston": 1, "severity": 1.0}]})
    with pytest.raises(scenarios.ScenarioError, match=r"piston 8 of a 7-piston pump: allowed 1 \.\. 7"):
        scenarios.from_dict({"duration": 0.3, "fidelity": "piston", "parameters": {"piston_bank.count": 7},
                             "faults": [{"kind": "piston-wear", "piston": 8, "severity": 1.0}]})
    with pytest.raises(scenarios.ScenarioError, match="'piston' is for slipper-wear and piston-wear only"):
        scenarios.from_dict({"duration": 0.3, "fidelity": "piston",
                             "faults": [{"kind": "jamming", "piston": 1, "severity": 1.0}]})
    with pytest.raises(scenarios.ScenarioError, match=r"piston fidelity allows 5 \.\. 13"):
        scenarios.from_dict({"duration": 0.3, "fidelity": "piston", "parameters": {"piston_bank.count": 15}})


def test_cli_simulates_at_piston_fidelity(tmp_path, capsys):
    from pump_env.cli import main

    out = tmp_path / "rated.npz"
    assert main(["simulate", "rated", "--fidelity", "piston", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "rated: ok" in text
    with np.load(out) as data:
        p = data["p_out"][data["t"] > 0.5]
    assert abs(p.mean() - 160e5) < 1.5e5 and np.ptp(p) > 0.1e5  # regulated, with its ripple


@pytest.mark.slow
def test_papers_erosion_story_holds_at_piston_fidelity(builtin_run):
    """Figure 14/15 at piston fidelity: worn edges 2 +/- 0.5 bar lower in every 3 L/min bin
    of delivered flow, as at mean-value fidelity, and the piston pump's outlet pressure
    within 1.5 bar of the mean-value one in every bin (cycle averages over the bin)."""
    from dynamics.simulator import simulate_batch
    from pump_env.envs.monitor import at_piston_fidelity
    from pump_env.scenarios import builtin

    new, worn = simulate_batch([at_piston_fidelity(builtin(n), 9).case()
                                for n in ("paper-erosion-new", "paper-erosion-worn")])
    mean_new = builtin_run("paper-erosion-new")
    assert new.ok and worn.ok
    t = new.t
    quiet = (np.mod(t - 0.5, 2.0) > 0.55) & (t > 1.0)  # no load pulse in the last 0.3 s
    flow = mean_new["q_out"] * 6e4
    for lo in range(3, 24, 3):
        sel = quiet & (flow >= lo) & (flow < lo + 3)
        assert sel.sum() > 50, lo
        assert -2.5e5 < np.mean(worn["p_out"][sel] - new["p_out"][sel]) < -1.5e5, lo
        assert abs(np.mean(new["p_out"][sel] - mean_new["p_out"][sel])) < 1.5e5, lo
