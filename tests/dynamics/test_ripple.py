"""Ripple fidelity's table (:mod:`dynamics.ripple`): the series, its fit, the table's
interpolation and file, the nodes' placement, and agreement with piston fidelity."""

import numpy as np
import pytest

from dynamics import ripple as R
from dynamics import ripple_build as B
from dynamics.blocks.shaft import RATED_SPEED
from dynamics.simulator import simulate_batch

N = 9


def _coefficients(rng, signals=len(R.SIGNALS)):
    return rng.normal(size=(signals, 2 * R.ORDERS + 1))


def test_the_fit_recovers_a_bank_order_series_and_ignores_other_orders():
    rng = np.random.default_rng(1)
    coef = _coefficients(rng, 1)[0]
    theta = np.linspace(0.0, 4 * np.pi, 2000, endpoint=False) + 0.3
    series = np.empty((theta.size, 1))
    R._series(coef[None, None, :], np.array([0]), theta, float(N), series)
    assert R.fit_orders(theta, series[:, 0], N) == pytest.approx(coef, abs=1e-9)
    # a shaft-order line (one piston unlike the others) is no bank order: the fit leaves it out
    assert R.fit_orders(theta, series[:, 0] + np.cos(theta), N) == pytest.approx(coef, abs=1e-9)


def test_the_series_kernel_sums_cosines_and_sines_of_the_bank_orders():
    rng = np.random.default_rng(2)
    coef = rng.normal(size=(50, 3, 2 * R.ORDERS + 1))
    theta = rng.uniform(0.0, 3e4, 50)  # a minute of shaft angle
    out = np.empty((50, 3))
    R._series(coef, np.arange(50), theta, float(N), out)
    k = np.arange(1, R.ORDERS + 1)
    expected = coef[:, :, 0] + np.einsum("rsk,rk->rs", coef[:, :, 1::2], np.cos(np.outer(theta, k * N))) \
        + np.einsum("rsk,rk->rs", coef[:, :, 2::2], np.sin(np.outer(theta, k * N)))
    assert out == pytest.approx(expected, abs=1e-9)


def test_the_series_blends_the_coefficients_linearly_between_knots():
    rng = np.random.default_rng(7)
    coef = rng.normal(size=(3, 2, 2 * R.ORDERS + 1))
    knots = np.array([0, 4, 10])
    theta = rng.uniform(0.0, 100.0, 11)
    out, each = np.empty((11, 2)), np.empty((11, 2))
    R._series(coef, knots, theta, float(N), out)
    blended = np.stack([np.interp(np.arange(11), knots, coef[:, s, c]) for s in range(2)
                        for c in range(coef.shape[2])], axis=1).reshape(11, 2, -1)
    R._series(blended, np.arange(11), theta, float(N), each)
    assert out == pytest.approx(each, abs=1e-12)


@pytest.mark.parametrize("n, every", [(11, 5), (12, 5), (13, 5), (10, 1), (7, 10), (401, 25)])
def test_upsampling_is_linear_interpolation_between_the_knots(n, every):
    knots = np.unique(np.append(np.arange(0, n, every), n - 1))
    values = np.random.default_rng(n).normal(size=knots.size)
    assert R.upsample(values, every, n) == pytest.approx(np.interp(np.arange(n), knots, values), abs=1e-12)


def _table(rng, grid):
    shape = tuple(len(a) for a in grid.axes()) + (len(R.SIGNALS), 2 * R.ORDERS + 1)
    return R.RippleTable(grid, N, rng.normal(size=shape), "test")


GRID = R.RippleGrid(pressures=(100e5, 150e5, 200e5), swash_angles=(0.05, 0.15, 0.3),
                    speeds=(470.0, 480.0, 500.0), temperatures=(0.0, 50.0, 100.0))


def test_the_table_interpolates_multilinearly_and_clamps_at_its_edges():
    rng = np.random.default_rng(3)
    grid = GRID
    axes = grid.axes()
    # a function linear in each axis is reproduced exactly between the nodes
    weights = rng.normal(size=(4, len(R.SIGNALS), 2 * R.ORDERS + 1))
    mesh = np.meshgrid(*[(a - a[0]) / (a[-1] - a[0]) for a in axes], indexing="ij")
    coef = sum(m[..., None, None] * w for m, w in zip(mesh, weights))
    coef = coef + mesh[0][..., None, None] * mesh[3][..., None, None] * weights[0]  # bilinear too
    table = R.RippleTable(grid, N, coef, "test")
    pts = np.stack([rng.uniform(a[0], a[-1], 30) for a in axes], axis=1)
    u = [(pts[:, d] - axes[d][0]) / (axes[d][-1] - axes[d][0]) for d in range(4)]
    expected = sum(u[d][:, None, None] * weights[d] for d in range(4)) + (u[0] * u[3])[:, None, None] * weights[0]
    assert table.at(*pts.T) == pytest.approx(expected, abs=1e-9)
    # outside the grid the edge value holds
    inside = table.at(200e5, 0.3, 500.0, 100.0)
    assert table.at(260e5, 0.5, 520.0, 130.0) == pytest.approx(inside)
    assert table.at(100e5, 0.05, 470.0, 0.0) == pytest.approx(coef[0, 0, 0, 0][None])


def test_a_table_file_round_trips_and_a_foreign_one_is_refused(tmp_path):
    rng = np.random.default_rng(4)
    table = _table(rng, GRID)
    path = tmp_path / "ripple.npz"
    table.save(path)
    back = R.RippleTable.load(path)
    assert back.grid == table.grid and back.pistons == N and back.key == "test"
    assert np.array_equal(back.coefficients, table.coefficients)
    bad = tmp_path / "bad.npz"
    with np.load(path) as f:
        data = dict(f)
    np.savez(bad, **{**data, "signals": np.array(["p_out"])})
    with pytest.raises(ValueError, match="other signals or orders"):
        R.RippleTable.load(bad)
    np.savez(bad, **{**data, "coefficients": data["coefficients"][:2]})
    with pytest.raises(ValueError, match="coefficients of shape"):
        R.RippleTable.load(bad)


@pytest.mark.parametrize("field, value", [("pressures", (2e7, 1e7)), ("speeds", ()), ("temperatures", (0.0, np.nan))])
def test_a_bad_grid_is_refused_naming_the_axis(field, value):
    axes = {"pressures": (1e7,), "swash_angles": (0.1,), "speeds": (480.0,), "temperatures": (40.0,), field: value}
    with pytest.raises(ValueError, match=f"ripple grid {field}"):
        R.RippleGrid(**axes)


def test_the_key_names_code_pistons_shaping_parameters_and_grid():
    key = B.table_key(N, GRID, code="a")
    assert key != B.table_key(N, GRID, code="b") and key != B.table_key(11, GRID, code="a")
    other = R.RippleGrid(GRID.pressures, GRID.swash_angles, GRID.speeds, (0.0, 60.0, 100.0))
    assert key != B.table_key(N, other, code="a") and key == B.table_key(N, GRID, code="a")
    assert key != B.table_key(N, GRID, {"line.length": 0.5}, code="a")
    # what a node sets itself, and the count the table is of, do not shape it
    assert key == B.table_key(N, GRID, {"compensator.spring.preload": 70.0, "piston_bank.count": 9.0}, code="a")
    assert B.table_key(N, GRID) == B.table_key(N, GRID, code=B.model_code())


def test_the_shaft_angle_is_the_piston_runs_after_its_run_in():
    t = np.linspace(0.0, 1.0, 1001)
    speed = 480.0 + 10.0 * t  # a ramp: the trapezoid is exact
    assert R.shaft_angle(t, speed) == pytest.approx(480.0 * R.RUN_IN + 480.0 * t + 5.0 * t ** 2)
    assert R.shaft_angle(t, speed, 2.0) == pytest.approx(2.0 + 480.0 * t + 5.0 * t ** 2)  # carried on


@pytest.mark.slow
def test_nodes_are_placed_at_their_pressure_and_swash_by_preload_and_area():
    """The mean-value equilibrium at each node's settings has the node's pressure and swash
    angle (on the stop: its pressure and the stop), higher pressures taking more preload
    and larger angles more area; a node short of the leakage's own flow is not reached."""
    nodes = np.array([[p, a, RATED_SPEED, 60.0] for p in (140e5, 200e5) for a in (0.05, 0.2, 0.35)]
                     + [[160e5, 0.002, RATED_SPEED, 120.0]])
    preload, area, reached = B.node_settings(nodes, {"piston_bank.count": float(N)})
    assert reached.tolist() == [True] * 6 + [False]
    got, _ = B._steady(nodes[:6], preload[:6], np.log(area[:6]), {})
    assert got[:, 0] == pytest.approx(nodes[:6, 0], rel=1e-4)
    assert got[[0, 1, 3, 4], 1] == pytest.approx(nodes[[0, 1, 3, 4], 1], rel=1e-4)
    stop = B.MEAN_VALUE.parameter_specs["swashplate.max_angle"].default
    assert got[[2, 5], 1] == pytest.approx(stop, rel=0.01)
    assert preload[3] > preload[0] and area[1] > area[0] and area[2] > area[1]


@pytest.mark.slow
def test_synthesis_on_a_table_matches_piston_fidelity_at_and_between_its_nodes(tmp_path, monkeypatch):
    """A table over two pressures and two swash angles at one speed and temperature, built
    on first use into the cache and read back from it: at a node, mean-value plus
    synthesised ripple is the piston run within the fit's residual; between nodes, the
    outlet pressure's mean within 0.1 bar and its N·f line within 5 % and 5°, the
    residual under 10 % of the ripple's RMS."""
    monkeypatch.setattr(B, "CACHE_BASE", tmp_path)
    monkeypatch.setattr(B, "_LOADED", {})
    grid = R.RippleGrid(pressures=(150e5, 180e5), swash_angles=(0.1, 0.16), speeds=(RATED_SPEED,),
                        temperatures=(60.0,))
    table = B.table_for(N, grid=grid, progress=False)
    assert B.table_path(table.key).is_file() and B.table_for(N, grid=grid) is table
    B._LOADED.clear()
    again = B.table_for(N, grid=grid)
    assert again is not table and np.array_equal(again.coefficients, table.coefficients)
    points = np.array([[150e5, 0.1, RATED_SPEED, 60.0], [165e5, 0.13, RATED_SPEED, 60.0]])
    preload, area, reached = B.node_settings(points, {"piston_bank.count": float(N)})
    assert reached.all()
    piston = simulate_batch(B.node_cases(points, preload, area, N, True))
    mean = simulate_batch(B.node_cases(points, preload, area, N, False))
    for k, (p, m) in enumerate(zip(piston, mean)):
        synth = R.synthesise(table, m.t, m.signals)
        x, y = p["p_out"][:-1], synth["p_out"][:-1]
        ripple = (x - x.mean()).std()
        theta = RATED_SPEED * (R.RUN_IN + p.t[:-1])
        line = [2 * np.mean((v - v.mean()) * np.exp(-1j * N * theta)) for v in (x, y)]
        assert abs(y.mean() - x.mean()) < (1e3 if k == 0 else 0.1e5)
        assert (x - y).std() < (0.01 if k == 0 else 0.1) * ripple
        assert abs(line[1]) == pytest.approx(abs(line[0]), rel=0.01 if k == 0 else 0.05)
        assert abs(np.degrees(np.angle(line[1] / line[0]))) < (0.5 if k == 0 else 5.0)
    # a file of another key under this one's name is refused, not used
    B._LOADED.clear()
    other = R.RippleTable(grid, N, table.coefficients, "0" * 16)
    other.save(B.table_path(table.key))
    with pytest.raises(ValueError, match="delete the file to rebuild it"):
        B.table_for(N, grid=grid)


def test_a_case_of_ripple_fidelity_is_refused_with_a_bad_table_or_count():
    from dynamics.simulator import Case

    table = _table(np.random.default_rng(5), GRID)
    with pytest.raises(ValueError, match="give a ripple table"):
        Case(duration=0.1, ripple=9).validate()
    with pytest.raises(ValueError, match="piston fidelity .pistons. or at ripple fidelity .ripple., not both"):
        Case(duration=0.1, ripple=table, pistons=9).validate()
    with pytest.raises(ValueError, match="synthesises the ripple of 9 pistons"):
        Case(duration=0.1, ripple=table, parameters={"piston_bank.count": 11.0}).validate()


@pytest.mark.slow
def test_the_rated_scenario_at_ripple_fidelity_matches_piston_fidelity(tmp_path, monkeypatch):
    """``fidelity: ripple`` end to end (scenario, table built on first use, simulator,
    ``pump-env simulate --fidelity ripple``) on a small grid about the rated point: the
    outlet pressure's mean within 0.1 bar of piston fidelity's and its lines N·f, 2N·f,
    3N·f within 5 % and 5°; signals outside :data:`SIGNALS` are the mean-value model's.
    The rated point's swash (0.264 rad) lies 7 mrad short of the stop, where the ripple
    changes fast with the angle: the grid needs its node at 0.265 (with 0.25 and the stop
    alone, the swash angle's residual is 27 % of its ripple; with it, under 1 %)."""
    from dynamics.simulator import simulate
    from pump_env.cli import main
    from pump_env.scenarios import builtin, from_dict

    monkeypatch.setattr(B, "CACHE_BASE", tmp_path)
    monkeypatch.setattr(B, "_LOADED", {})
    monkeypatch.setattr(B, "DEFAULT_GRID", R.RippleGrid(pressures=(150e5, 170e5), swash_angles=(0.25, 0.265, 0.3),
                                                        speeds=(RATED_SPEED,), temperatures=(40.0, 80.0)))
    # four whole revolutions, so that the means are the cycle's
    data = {**builtin("rated").model_dump(mode="json"), "duration": 8 * np.pi / RATED_SPEED, "output_rate": 50_000.0}
    runs = {f: simulate(from_dict({**data, "fidelity": f}).case()) for f in ("mean", "piston", "ripple")}
    theta = R.shaft_angle(runs["piston"].t, runs["piston"]["speed"])[:-1]
    x, y = runs["piston"]["p_out"][:-1], runs["ripple"]["p_out"][:-1]
    assert abs(x.mean() - y.mean()) < 0.1e5
    for k in (1, 2, 3):
        line = [2 * np.mean((v - v.mean()) * np.exp(-1j * k * N * theta)) for v in (x, y)]
        assert abs(line[1]) == pytest.approx(abs(line[0]), rel=0.05), k
        assert abs(np.degrees(np.angle(line[1] / line[0]))) < 5.0, k
    assert np.array_equal(runs["ripple"]["q_relief"], runs["mean"]["q_relief"])
    assert not np.array_equal(runs["ripple"]["q_case"], runs["mean"]["q_case"])
    out = tmp_path / "ripple.npz"
    scenario = tmp_path / "rated.json"
    import json

    scenario.write_text(json.dumps(data))
    assert main(["simulate", str(scenario), "--fidelity", "ripple", "--out", str(out)]) == 0
    with np.load(out) as f:
        assert np.array_equal(f["p_out"], runs["ripple"]["p_out"])


def test_the_ripple_table_command_refuses_bad_arguments_before_building():
    from pump_env.cli import main

    with pytest.raises(SystemExit, match="--pistons = 4: allowed 5 .. 13"):
        main(["ripple-table", "--pistons", "4"])
    with pytest.raises(SystemExit, match="--workers = 0: allowed 1 or more"):
        main(["ripple-table", "--workers", "0"])


def test_the_ripple_table_command_reports_a_cached_table(tmp_path, monkeypatch, capsys):
    """A table already in the cache is found, not built again: the command names it."""
    from pump_env.cli import main

    monkeypatch.setattr(B, "CACHE_BASE", tmp_path)
    monkeypatch.setattr(B, "_LOADED", {})
    table = _table(np.random.default_rng(6), R.DEFAULT_GRID)
    table.key = B.table_key(N, R.DEFAULT_GRID)
    path = B.table_path(table.key)
    path.parent.mkdir(parents=True)
    table.save(path)
    assert main(["ripple-table", "--pistons", "9"]) == 0
    out = capsys.readouterr().out
    assert f"ripple table {table.key} (9 pistons, 7x11x5x8 nodes)" in out and out.rstrip().endswith("cached")


def _agreement_quotes(result: dict) -> list[str]:
    """The sentences' numbers the README states from ``benchmarks/results/ripple-agreement.json``."""
    points = result["steady_points"]
    shape = "×".join(str(len(v)) for v in result["grid"].values())
    rated, step = result["scenarios"]["rated"], result["scenarios"]["paper-jamming-healthy"]
    speed = result["speed"]
    worst = {n: max(p[f"{n}_residual"] for p in points) for n in ("p_out", "q_case", "torque", "swash_angle")}
    return [
        f"{result['nodes']} nodes ({shape}) in {result['build']['wall_s']:.0f} s on {result['build']['workers']} workers",
        f"On {len(points)} steady points",
        f"the mean outlet pressure is within {max(abs(p['p_out_mean_error_bar']) for p in points):.2f} bar of "
        f"piston fidelity's",
        f"its lines N·f, 2N·f and 3N·f within {100 * max(abs(e) for p in points for e in p['p_out_line_ratio_error']):.1f} "
        f"% and {max(abs(e) for p in points for e in p['p_out_line_phase_deg']):.1f}°",
        f"{100 * worst['p_out']:.0f} % of the ripple's RMS in the outlet pressure, {100 * worst['q_case']:.0f} % in the "
        f"case drain flow, {100 * worst['torque']:.0f} % in the torque and {100 * worst['swash_angle']:.0f} % in the "
        "swash angle",
        f"`rated` agrees per revolution within {rated['revolution_mean_error_bar_max']:.2f} bar and "
        f"{100 * rated['revolution_peak_to_peak_error_max']:.1f} % peak-to-peak",
        f"up to {step['revolution_mean_error_bar_max']:.1f} bar and {100 * step['revolution_peak_to_peak_error_max']:.0f} %"
        f" (95 % of its revolutions within {100 * step['revolution_peak_to_peak_error_p95']:.0f} % peak-to-peak)",
        f"{speed['real_time_factor']['ripple']:.0f} times real time against piston fidelity's "
        f"{speed['real_time_factor']['piston']:.1f} ({speed['ripple_against_piston']:.0f} times faster) and the "
        f"mean-value model's {speed['real_time_factor']['mean']:.1f}",
        *_wear_quotes(result),
    ]


def _mean_quote(points: list[dict]) -> list[str]:
    """The mean outlet pressure's agreement: within the second largest error but at the
    point of the largest, named by its wear, temperature and stroke."""
    ranked = sorted(points, key=lambda p: abs(p["p_out_mean_error_bar"]), reverse=True)
    worst = ranked[0]
    return [f"the mean outlet pressure within {abs(ranked[1]['p_out_mean_error_bar']):.2f} bar but at "
            f"{worst['wear_um']:.0f} µm of {worst['kind'].replace('_', ' ')} in oil at {worst['temperature_c']:.0f} °C, "
            f"{abs(worst['p_out_mean_error_bar']):.2f} bar (the worn pump strokes "
            f"{1000 * (worst['swash_rad'] - worst['swash_mean_rad']):.0f} mrad short"]


def _wear_quotes(result: dict) -> list[str]:
    """The one-worn-piston sentences' numbers, from the same results file: accuracy over the
    points whose reference resolves the line (a healthy pump's own line under a tenth of it)."""
    wear, table = result["wear_points"], result["wear_table"]
    shape = "×".join(str(len(v)) for v in table["grid"].values())
    ok = [p for p in wear if p["resolved"]]
    worst = {s: (max(abs(p[f"{s}_shaft_line_ratio_error"]) for p in ok),
                 max(abs(p[f"{s}_shaft_line_phase_deg"]) for p in ok)) for s in ("p_out", "q_case")}
    cold = [p for p in wear if not p["resolved"]]
    return [
        f"on a {shape} grid ({table['runs']} runs in {table['build']['wall_s']:.0f} s on "
        f"{table['build']['workers']} workers)",
        f"On {len(wear)} steady points with 2 to 40 µm of either wear on a piston drawn from the nine",
        f"on the {len(ok)} whose reference resolves it",
        f"the outlet pressure's shaft-order line is within {100 * worst['p_out'][0]:.1f} % and "
        f"{worst['p_out'][1]:.1f}° of piston fidelity's and the case drain's within {100 * worst['q_case'][0]:.1f} % "
        f"and {worst['q_case'][1]:.1f}°",
        f"at least {min(min(p['p_out_shaft_line_over_spread'], p['q_case_shaft_line_over_spread']) for p in ok):.0f} "
        "times that of the same wear spread over all nine",
        *_mean_quote(ok),
        *(f"at {p['temperature_c']:.0f} °C a healthy pump's own line over the two revolutions is "
          f"{100 * p['p_out_healthy_over_worn']:.0f} %" for p in cold),
    ]


def test_the_readme_quotes_the_committed_agreement_of_ripple_with_piston_fidelity():
    """README's ripple-fidelity numbers are those of ``python benchmarks/ripple_agreement.py``
    (committed results), run on today's default grid and model version."""
    import json

    from pump_env.versions import MODEL_VERSION
    from tests.helpers import ROOT

    result = json.loads((ROOT / "benchmarks" / "results" / "ripple-agreement.json").read_text())
    assert result["model_version"] == MODEL_VERSION and result["pistons"] == N
    assert tuple(tuple(v) for v in result["grid"].values()) == tuple(tuple(a) for a in R.DEFAULT_GRID.axes())
    assert len(result["steady_points"]) >= 20 and len(result["wear_points"]) >= 20
    from dynamics.ripple_wear import LEVELS, WEAR_GRID

    assert tuple(tuple(v) for v in result["wear_table"]["grid"].values()) == tuple(tuple(a) for a in WEAR_GRID.axes())
    assert result["wear_table"]["levels_um"] == pytest.approx([v * 1e6 for v in LEVELS])
    readme = " ".join((ROOT / "README.md").read_text().split())
    for quote in _agreement_quotes(result):
        assert quote in readme, quote
    # "the largest outlet-pressure offset and case-drain residual come at the one point within
    # 5 mrad of the swash stop, in oil at 1 °C"
    stop = B.MEAN_VALUE.parameter_specs["swashplate.max_angle"].default
    points = result["steady_points"]
    near = [p for p in points if p["swash_rad"] >= stop - 0.005]
    worst = {max(points, key=lambda p: abs(p["p_out_mean_error_bar"]))["swash_rad"],
             max(points, key=lambda p: p["q_case_residual"])["swash_rad"]}
    assert len(near) == 1 and worst == {near[0]["swash_rad"]} and round(near[0]["temperature_c"]) == 1
    assert "come at the one point within 5 mrad of the swash stop, in oil at 1 °C" in readme


@pytest.mark.slow
def test_a_jam_at_ripple_fidelity_keeps_the_mean_value_models_timing(tmp_path, monkeypatch):
    """What ripple fidelity does not reproduce, as the README says: a transient follows the
    mean-value model. On ``paper-jamming`` the ripple run's per-revolution mean outlet
    pressure is the mean-value run's plus the table's offset (within 0.5 bar, every
    revolution), so the jam's pressure excursion starts and peaks in the same revolution."""
    from dynamics.simulator import simulate
    from pump_env.scenarios import builtin, from_dict

    monkeypatch.setattr(B, "CACHE_BASE", tmp_path)
    monkeypatch.setattr(B, "_LOADED", {})
    monkeypatch.setattr(B, "DEFAULT_GRID", R.RippleGrid(pressures=(150e5, 200e5), swash_angles=(0.05, 0.265, 0.3),
                                                        speeds=(RATED_SPEED,), temperatures=(60.0,)))
    data = {**builtin("paper-jamming").model_dump(mode="json"), "output_rate": 20_000.0}
    runs = {f: simulate(from_dict({**data, "fidelity": f}).case()) for f in ("mean", "ripple")}
    theta = R.shaft_angle(runs["mean"].t, runs["mean"]["speed"])
    rev = np.floor(theta / (2 * np.pi)).astype(int)
    whole = np.unique(rev)[1:-1]
    means = {f: np.array([r["p_out"][rev == k].mean() for k in whole]) for f, r in runs.items()}
    offset = np.abs(B.table_for(N).coefficients[..., R.SIGNALS.index("p_out"), 0]).max()
    assert np.abs(means["ripple"] - means["mean"]).max() < offset + 0.5e5
    assert np.argmax(means["ripple"]) == np.argmax(means["mean"])
    jump = {f: np.argmax(np.diff(m) > 5e5) for f, m in means.items()}
    assert jump["ripple"] == jump["mean"] > 0
