"""One worn piston at ripple fidelity (:class:`dynamics.ripple.WearTable`,
:mod:`dynamics.ripple_wear`): the equivalent gap, the table's reading and file, the
worn piston's angle, the case and scenario plumbing, and agreement with piston fidelity."""

import numpy as np
import pytest

from dynamics import ripple as R
from dynamics import ripple_build as B
from dynamics import ripple_wear as W
from dynamics import signals as sg
from dynamics.blocks.shaft import RATED_SPEED
from dynamics.simulator import Case, simulate_batch

N = 9
GRID = R.RippleGrid(pressures=(100e5, 200e5), swash_angles=(0.05, 0.3), speeds=(480.0,), temperatures=(0.0, 100.0))
SLIPPER, BORE = 7.9e-6, 10e-6  # the default pump's unworn gaps [m]


def _wear_table(rng, grid=GRID, levels=(5e-6, 20e-6), orders=2 * N):
    shape = (len(R.WEAR_GAPS), len(levels)) + tuple(len(a) for a in grid.axes()) + (len(R.SIGNALS), 2 * orders + 1)
    return R.WearTable(grid, N, levels, (SLIPPER, BORE), rng.normal(size=shape), "test")


def test_the_equivalent_gap_leaks_as_the_worn_pistons_do_by_the_cubic_law():
    h, w = 8e-6, np.array([0.0, 2e-6, 40e-6])
    eq = R.equivalent_gap(h, [w], N)
    assert eq[0] == pytest.approx(h, rel=1e-14)
    assert N * eq ** 3 == pytest.approx((N - 1) * h ** 3 + (h + w) ** 3, rel=1e-12)
    two = R.equivalent_gap(h, [5e-6, 10e-6], N)
    assert N * two ** 3 == pytest.approx((N - 2) * h ** 3 + (h + 5e-6) ** 3 + (h + 10e-6) ** 3, rel=1e-12)
    assert R.wear_growth(h, 0.0, h) == 0.0 and R.wear_growth(h, h, h) == pytest.approx(7.0)


def test_a_signal_of_signals_follows_a_nonlinear_law_between_breakpoints_and_keeps_steps():
    a = sg.ramp(1.0, 3.0, 0.0, 2.0)
    b = sg.step(2.0, 1.0, 3.0)
    law = lambda x, y: x ** 2 * y  # noqa: E731
    one = sg.combine([a, b], law)
    assert one.times == (1.0, 2.0, 2.0, 3.0)  # the step at 2 s is kept, both limits
    t = np.linspace(0.0, 4.0, 401)
    fine = sg.combine([a, b], law, pieces=16)
    exact = law(a(t), b(t))
    assert np.max(np.abs(fine(t) - exact)) < 0.01 < np.max(np.abs(one(t) - exact))
    assert sg.combine([a], lambda x: x)(t) == pytest.approx(a(t), abs=1e-15)
    with pytest.raises(ValueError, match="pieces = 0"):
        sg.combine([a], law, pieces=0)


def test_the_wear_table_reads_its_grid_and_blends_linearly_between_levels():
    rng = np.random.default_rng(11)
    table = _wear_table(rng)
    at = (150e5, 0.2, 480.0, 60.0)
    lo, hi = table.at(1, 5e-6, *at), table.at(1, 20e-6, *at)
    assert lo == pytest.approx(R._on_grid(GRID, table.coefficients[1, 0], *at))
    growth = [R.wear_growth(BORE, w, BORE) for w in (5e-6, 10e-6, 20e-6)]  # blended in the growth
    assert table.at(1, 10e-6, *at) == pytest.approx(lo + (hi - lo) * (growth[1] - growth[0]) / (growth[2] - growth[0]))
    assert table.at(1, 1e-6, *at) == pytest.approx(lo) and table.at(1, 60e-6, *at) == pytest.approx(hi)
    rows = table.at(0, np.array([5e-6, 20e-6]), *(np.array([v, v]) for v in at))
    assert rows[0] == pytest.approx(table.at(0, 5e-6, *at)[0]) and rows[1] == pytest.approx(table.at(0, 20e-6, *at)[0])


def test_unreached_nodes_take_the_nearest_reached_along_swash_then_pressure():
    grid = R.RippleGrid(pressures=(1e7, 2e7, 3e7), swash_angles=(0.1, 0.2, 0.3), speeds=(480.0,),
                        temperatures=(40.0,))
    coef = np.arange(9.0).reshape(3, 3, 1, 1, 1, 1)
    viscosity = np.arange(9.0).reshape(3, 3, 1, 1) + 100.0
    good = np.ones((3, 3, 1, 1), dtype=bool)
    good[0, 0] = False  # a swash short of the leakage's: the next swash node's
    good[2] = False  # a pressure the pump cannot hold: the nearest held pressure's
    filled, mu = B._fill_unreached(grid, coef.copy(), viscosity.copy(), good)
    assert filled[:, :, 0, 0, 0, 0].tolist() == [[1.0, 1.0, 2.0], [3.0, 4.0, 5.0], [3.0, 4.0, 5.0]]
    assert mu[2, :, 0, 0].tolist() == [103.0, 104.0, 105.0]
    with pytest.raises(RuntimeError, match="no node reached at 480 rad/s, 40 °C"):
        B._fill_unreached(grid, coef.copy(), viscosity.copy(), np.zeros_like(good))


def test_a_wear_table_file_round_trips_and_a_foreign_one_is_refused(tmp_path):
    table = _wear_table(np.random.default_rng(12))
    path = tmp_path / "wear.npz"
    table.save(path)
    back = R.WearTable.load(path)
    assert (back.grid, back.levels, back.gaps, back.key, back.orders) == (GRID, (5e-6, 20e-6), (SLIPPER, BORE),
                                                                          "test", 2 * N)
    assert np.array_equal(back.coefficients, table.coefficients)
    with np.load(path) as f:
        data = dict(f)
    bad = tmp_path / "bad.npz"
    np.savez(bad, **{**data, "kinds": np.array(["slipper_wear"])})
    with pytest.raises(ValueError, match="other kinds, signals or scaling"):
        R.WearTable.load(bad)
    np.savez(bad, **{**data, "coefficients": data["coefficients"][:, :1]})
    with pytest.raises(ValueError, match="coefficients of shape"):
        R.WearTable.load(bad)


def test_a_worn_piston_is_read_at_its_own_angle_and_scaled_by_its_growth():
    """Piston k's ripple is piston 1's a phase 2π(k − 1)/N later (the chambers' phases),
    times the growth; with no worn piston synthesis is unchanged."""
    rng = np.random.default_rng(13)
    bank = R.RippleTable(GRID, N, rng.normal(size=tuple(len(a) for a in GRID.axes()) + (len(R.SIGNALS), 2 * R.ORDERS
                                                                                          + 1)), "test")
    t = np.linspace(0.0, 0.05, 501)
    signals = {"p_out": np.full(t.size, 150e5), "swash_angle": np.full(t.size, 0.2), "speed": np.full(t.size, 480.0),
               "oil_temperature": np.full(t.size, 60.0), "viscosity": np.full(t.size, 0.01)}
    signals.update({s: np.zeros(t.size) for s in R.SIGNALS if s not in signals})
    plain = R.synthesise(bank, t, signals)
    with pytest.raises(ValueError, match="needs the ripple table's wear table"):
        R.synthesise(bank, t, signals, worn=[(1, 0, sg.constant(1e-5), sg.constant(SLIPPER))])
    bank.wear = _wear_table(rng)
    assert all(np.array_equal(R.synthesise(bank, t, signals)[s], plain[s]) for s in R.SIGNALS)
    theta = R.shaft_angle(t, signals["speed"])
    w = 10e-6
    for k in (1, 4):
        got = R.synthesise(bank, t, signals, worn=[(k, 1, sg.constant(w), sg.constant(BORE))])
        coef = bank.wear.at(1, w, 150e5, 0.2, 480.0, 60.0) * R.wear_growth(BORE, w, BORE)
        series = np.empty((t.size, len(R.SIGNALS)))
        R._series(coef, np.array([0]), theta + 2 * np.pi * (k - 1) / N, 1.0, series)
        for s, name in enumerate(R.SIGNALS):
            scale = 100.0 ** R.WEAR_VISCOSITY_POWER[name]  # 1 / viscosity, to its power
            assert got[name] - plain[name] == pytest.approx(scale * series[:, s], rel=1e-9, abs=1e-9), (k, name)


def test_a_case_runs_its_worn_pistons_mean_value_model_with_the_equivalent_gap():
    ramp = sg.ramp(0.0, 1.0, 0.0, 40e-6)
    case = Case(duration=1.0, parameters={"piston_bank.count": 9.0},
                modulations={"leakage.slipper.film": sg.constant(1e-6)},
                worn={"piston_3.slipper_wear": ramp, "piston_5.bore_wear": sg.constant(4e-6)})
    case.validate()
    mods = case.mean_modulations()
    t = np.linspace(0.0, 1.0, 201)
    film = R.equivalent_gap(SLIPPER + 1e-6, [ramp(t)], N)
    leaks = (SLIPPER + mods["leakage.slipper.film"](t)) ** 3 / film ** 3  # the cubic law's flow, got / exact
    assert np.max(np.abs(leaks - 1.0)) < 0.005
    ends = (SLIPPER + sg.combine([ramp], lambda w: R.equivalent_gap(SLIPPER + 1e-6, [w], N) - SLIPPER)(t)) ** 3
    assert np.max(ends / film ** 3) > 1.1  # its breakpoints alone would not do
    assert mods["leakage.piston.clearance"](t) == pytest.approx(R.equivalent_gap(BORE, [4e-6], N) - BORE)
    names = case.layout().input_names
    chans = dict(zip(names, case.channel_signals()))
    assert chans["leakage.slipper.film"].values == mods["leakage.slipper.film"].values  # the model runs with it
    worn = {(k, kind): (w, base) for k, kind, w, base in case.worn_pistons()}
    assert set(worn) == {(3, 0), (5, 1)}
    assert worn[(3, 0)][1](0.5) == pytest.approx(SLIPPER + 1e-6) and worn[(5, 1)][1](0.5) == pytest.approx(BORE)


@pytest.mark.parametrize("worn, pistons, message", [
    ({"piston_1.slipper_wear": sg.constant(1e-6)}, 9, "at piston fidelity one piston's wear is a modulation"),
    ({"piston_10.slipper_wear": sg.constant(1e-6)}, None, r"K in 1 \.\. 9"),
    ({"piston_1.phase": sg.constant(0.1)}, None, "give piston_K.slipper_wear or piston_K.bore_wear"),
    ({"piston_1.bore_wear": sg.constant(-1e-6)}, None, r"spans -1e-06 \.\. -1e-06 m: allowed 0 \.\. 0.0001 m"),
])
def test_a_bad_worn_piston_is_refused_naming_it(worn, pistons, message):
    with pytest.raises(ValueError, match=message):
        Case(duration=1.0, worn=worn, pistons=pistons).validate()


def test_a_scenario_wears_one_piston_at_ripple_fidelity_and_not_at_mean_value_fidelity():
    from pump_env.scenarios import ScenarioError, builtin, from_dict

    data = {**builtin("rated").model_dump(mode="json"), "duration": 1.0,
            "faults": [{"kind": "piston-wear", "onset": 0.2, "value": 20e-6, "piston": 4}]}
    case = from_dict({**data, "fidelity": "ripple"}).case(with_table=False)
    assert list(case.worn) == ["piston_4.bore_wear"] and "piston_4.bore_wear" not in case.modulations
    assert case.worn["piston_4.bore_wear"](1.0) == pytest.approx(10e-6)
    assert "piston_4.bore_wear" in from_dict({**data, "fidelity": "piston"}).case().modulations
    with pytest.raises(ScenarioError, match="needs fidelity: piston or ripple"):
        from_dict(data)
    data["faults"][0]["piston"] = 6
    with pytest.raises(ScenarioError, match=r"piston 6 of a 5-piston pump: allowed 1 \.\. 5"):
        from_dict({**data, "fidelity": "ripple", "parameters": {"piston_bank.count": 5.0}})


def test_the_wear_key_names_the_bank_table_and_the_grid():
    bank = R.RippleTable(GRID, N, np.zeros(1), "a" * 16)
    key = W.wear_key(bank, GRID)
    assert key == W.wear_key(bank, GRID, {"compensator.spring.preload": 70.0})
    assert key != W.wear_key(R.RippleTable(GRID, N, np.zeros(1), "b" * 16), GRID)
    assert key != W.wear_key(bank, R.RippleGrid(GRID.pressures, GRID.swash_angles, GRID.speeds, (0.0, 50.0)))
    assert key != W.wear_key(bank, GRID, {"leakage.slipper.film": 9e-6})


def _shaft_line(x, theta):
    return 2 * np.mean((x - x.mean()) * np.exp(-1j * theta))


@pytest.mark.slow
def test_one_worn_piston_at_ripple_fidelity_matches_piston_fidelity(tmp_path, monkeypatch):
    """Tables on a small grid, built on first use into the cache: a slipper worn on piston
    3 and a bore on piston 7, between the grid's nodes, give the shaft-order line of the
    outlet pressure and the case drain within 10 % and 5° of piston fidelity's, and over
    ten times that of the same wear on every piston."""
    monkeypatch.setattr(B, "CACHE_BASE", tmp_path)
    monkeypatch.setattr(B, "_LOADED", {})
    monkeypatch.setattr(W, "_LOADED", {})
    grid = R.RippleGrid(pressures=(150e5, 180e5), swash_angles=(0.1, 0.2), speeds=(RATED_SPEED,),
                        temperatures=(40.0, 80.0))
    table = W.with_wear(B.table_for(N, grid=grid, progress=False), grid=grid, progress=False)
    assert W.wear_path(table.wear.key).is_file()
    gaps = W.base_gaps(None)
    point = np.array([[165e5, 0.15, RATED_SPEED, 60.0]])
    for kind, name, piston, wear in ((0, "slipper_wear", 3, 25e-6), (1, "bore_wear", 7, 8e-6)):
        gap = R.WEAR_GAPS[name]
        eq = {gap: float(R.equivalent_gap(gaps[kind], [wear], N))}
        preload, area, reached = B.node_settings(point, {**eq, "piston_bank.count": float(N)})
        assert reached.all()
        one = simulate_batch(B.node_cases(point, preload, area, N, True, {f"piston_{piston}.{name}": wear}))[0]
        spread = simulate_batch(B.node_cases(point, preload, area, N, True, {gap: gaps[kind] + wear}))[0]
        mean = simulate_batch(B.node_cases(point, preload, area, N, False, eq))[0]
        synth = R.synthesise(table, mean.t, mean.signals,
                             worn=[(piston, kind, sg.constant(wear), sg.constant(gaps[kind]))])
        theta = RATED_SPEED * (R.RUN_IN + one.t[:-1])
        for signal in ("p_out", "q_case"):
            ref, got = (_shaft_line(r[signal][:-1], theta) for r in (one, synth))
            assert abs(got) == pytest.approx(abs(ref), rel=0.10), (name, signal)
            assert abs(np.degrees(np.angle(got / ref))) < 5.0, (name, signal)
            assert abs(got) > 10 * abs(_shaft_line(spread[signal][:-1], theta)), (name, signal)
        assert abs(synth["p_out"].mean() - one["p_out"].mean()) < 0.1e5
