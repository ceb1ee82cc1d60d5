"""Ripple fidelity against piston fidelity, its table's build time and its speed.

    python benchmarks/ripple_agreement.py [--points 20] [--workers 2] [--seed 0]

1. The default table of the 9-piston pump (``dynamics.ripple_build.table_for``): built
   if the cache lacks it, its build time in wall and core seconds.
2. Steady points drawn uniformly over the envelope (outlet pressure, swash angle, the
   governor's speed band, oil temperature), each placed as a table node is and run at
   both fidelities: the outlet pressure's mean difference and its lines N·f, 2N·f, 3N·f
   (amplitude ratio, phase), and the residual of each synthesised signal as a share of
   the piston ripple's RMS.
3. One worn piston: steady points drawn as in 2, each with a slipper or a bore worn by
   2-40 µm on a piston drawn from the nine (the wear table built if the cache lacks it):
   the shaft-order line of the outlet pressure and the case drain at both fidelities
   (amplitude ratio, phase), and against the same wear spread over all pistons; a point
   is resolved where a healthy pump's line over the same revolutions (the piston run's
   own floor: in cold oil it has not settled within its run-in) is under a tenth of it.
4. Built-in scenarios at both fidelities: per revolution, the outlet pressure's mean
   difference and its peak-to-peak ratio.
5. Speed: one sampled 60 s flight at mean-value, ripple and piston fidelity, 50 kHz
   output, one pump (one thread), wall seconds side by side in one run.

Writes ``benchmarks/results/ripple-agreement.json``; the figures go in notes, not tests.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

from dynamics import ripple as R
from dynamics import ripple_build as B
from dynamics import ripple_wear as W
from dynamics.blocks.shaft import RATED_SPEED
from dynamics.simulator import simulate, simulate_batch

HERE = pathlib.Path(__file__).parent
RESULT = HERE / "results" / "ripple-agreement.json"
PISTONS = 9
#: The envelope the steady points are drawn from: outlet pressure [Pa], swash angle [rad],
#: speed [x rated], oil temperature [°C].
ENVELOPE = {"pressure": (130e5, 200e5), "swash": (0.03, 0.268), "speed": (0.98, 1.02), "temperature": (-30.0, 125.0)}
CHECKED = ("p_out", "q_case", "p_case", "torque", "swash_angle")


def lines(x: np.ndarray, theta: np.ndarray, orders=(1, 2, 3)) -> np.ndarray:
    """Complex amplitudes of ``x``'s bank-order lines k·N·f over shaft angles ``theta``."""
    d = x - x.mean()
    return np.array([2 * np.mean(d * np.exp(-1j * k * PISTONS * theta)) for k in orders])


def steady_points(table, count: int, seed: int) -> list[dict]:
    rng = np.random.default_rng(seed)
    env = ENVELOPE
    points = np.stack([rng.uniform(*env["pressure"], count), rng.uniform(*env["swash"], count),
                       rng.uniform(*env["speed"], count) * RATED_SPEED, rng.uniform(*env["temperature"], count)], 1)
    preload, area, reached = B.node_settings(points, {"piston_bank.count": float(PISTONS)})
    rows = []
    for i in np.flatnonzero(reached):
        settings = (points[i:i + 1], preload[i:i + 1], area[i:i + 1], PISTONS)
        piston = simulate_batch(B.node_cases(*settings, True))[0]
        mean = simulate_batch(B.node_cases(*settings, False))[0]
        synth = R.synthesise(table, mean.t, mean.signals)
        theta = R.shaft_angle(piston.t, piston["speed"])[:-1]
        row = {"pressure_bar": points[i, 0] / 1e5, "swash_rad": points[i, 1], "speed_rated": points[i, 2] / RATED_SPEED,
               "temperature_c": points[i, 3]}
        x, y = piston["p_out"][:-1], synth["p_out"][:-1]
        row["p_out_mean_error_bar"] = float((y.mean() - x.mean()) / 1e5)
        ref, got = lines(x, theta), lines(y, theta)
        row["p_out_line_ratio_error"] = [float(abs(g) / abs(r) - 1) for r, g in zip(ref, got)]
        row["p_out_line_phase_deg"] = [float(np.degrees(np.angle(g / r))) for r, g in zip(ref, got)]
        for name in CHECKED:
            a, b = piston[name][:-1], synth[name][:-1]
            row[f"{name}_residual"] = float((a - b).std() / (a - a.mean()).std())
        rows.append(row)
        print(f"  {row['pressure_bar']:.0f} bar, {row['swash_rad']:.3f} rad, {row['temperature_c']:.0f} °C: p_out "
              f"{row['p_out_mean_error_bar']:+.3f} bar, line N·f {100 * row['p_out_line_ratio_error'][0]:+.1f} %, "
              + ", ".join(f"{n} {100 * row[f'{n}_residual']:.0f} %" for n in CHECKED), flush=True)
    return rows


def wear_points(table, count: int, seed: int) -> list[dict]:
    """One worn piston at ``count`` steady points: ripple against piston fidelity, and
    against the same wear on every piston (at piston fidelity)."""
    from dynamics import signals as sg

    rng = np.random.default_rng([seed, 1])
    env = ENVELOPE
    gaps = W.base_gaps(None)
    rows = []
    for _ in range(count):
        point = np.array([[rng.uniform(*env["pressure"]), rng.uniform(*env["swash"]),
                           rng.uniform(*env["speed"]) * RATED_SPEED, rng.uniform(*env["temperature"])]])
        kind = int(rng.integers(len(R.WEAR_GAPS)))
        name, gap = list(R.WEAR_GAPS.items())[kind]
        piston, wear = int(rng.integers(1, PISTONS + 1)), float(rng.uniform(2e-6, 40e-6))
        eq = {gap: float(R.equivalent_gap(gaps[kind], [wear], PISTONS))}
        preload, area, reached = B.node_settings(point, {**eq, "piston_bank.count": float(PISTONS)})
        if not reached[0]:
            continue
        one = simulate_batch(B.node_cases(point, preload, area, PISTONS, True, {f"piston_{piston}.{name}": wear}))[0]
        spread = simulate_batch(B.node_cases(point, preload, area, PISTONS, True, {gap: gaps[kind] + wear}))[0]
        healthy = simulate_batch(B.node_cases(point, preload, area, PISTONS, True))[0]
        mean = simulate_batch(B.node_cases(point, preload, area, PISTONS, False, eq))[0]
        synth = R.synthesise(table, mean.t, mean.signals,
                             worn=[(piston, kind, sg.constant(wear), sg.constant(gaps[kind]))])
        theta = R.shaft_angle(one.t, one["speed"])[:-1]
        row = {"pressure_bar": point[0, 0] / 1e5, "swash_rad": point[0, 1], "speed_rated": point[0, 2] / RATED_SPEED,
               "temperature_c": point[0, 3], "kind": name, "piston": piston, "wear_um": wear * 1e6,
               "swash_mean_rad": float(one["swash_angle"].mean()),
               "p_out_mean_error_bar": float((synth["p_out"].mean() - one["p_out"].mean()) / 1e5)}
        for signal in ("p_out", "q_case"):
            ref, got, even = (shaft_line(r[signal][:-1], theta) for r in (one, synth, spread))
            row[f"{signal}_shaft_line_ratio_error"] = float(abs(got) / abs(ref) - 1)
            row[f"{signal}_shaft_line_phase_deg"] = float(np.degrees(np.angle(got / ref)))
            row[f"{signal}_shaft_line_over_spread"] = float(abs(got) / abs(even))
            # the reference's own floor: a healthy pump's line over the same two revolutions (in
            # cold oil the piston model has not settled within its run-in, and the drift shows here)
            row[f"{signal}_healthy_over_worn"] = float(abs(shaft_line(healthy[signal][:-1], theta)) / abs(ref))
        row["resolved"] = bool(max(row["p_out_healthy_over_worn"], row["q_case_healthy_over_worn"]) < 0.1)
        rows.append(row)
        print(f"  {row['pressure_bar']:.0f} bar, {row['swash_rad']:.3f} rad, {row['temperature_c']:.0f} °C, {name} "
              f"{row['wear_um']:.0f} µm on piston {piston}: shaft line p_out "
              f"{100 * row['p_out_shaft_line_ratio_error']:+.1f} % {row['p_out_shaft_line_phase_deg']:+.1f}°, q_case "
              f"{100 * row['q_case_shaft_line_ratio_error']:+.1f} % {row['q_case_shaft_line_phase_deg']:+.1f}°, "
              f"{row['p_out_shaft_line_over_spread']:.0f}x spread; mean {row['p_out_mean_error_bar']:+.3f} bar"
              + ("" if row["resolved"] else "; not resolved: a healthy pump's line is "
                 f"{100 * row['p_out_healthy_over_worn']:.0f} % of it"), flush=True)
    return rows


def shaft_line(x: np.ndarray, theta: np.ndarray) -> complex:
    """The complex amplitude of ``x``'s line at the shaft's frequency, over shaft angles ``theta``."""
    return complex(2 * np.mean((x - x.mean()) * np.exp(-1j * theta)))


def builtin_runs(names, rate: float) -> dict:
    from pump_env.scenarios import builtin, from_dict

    out = {}
    for name in names:
        data = {**builtin(name).model_dump(mode="json"), "output_rate": rate}
        runs, wall = {}, {}
        for fidelity in ("piston", "ripple"):
            t0 = time.perf_counter()
            runs[fidelity] = simulate(from_dict({**data, "fidelity": fidelity}).case())
            wall[fidelity] = time.perf_counter() - t0
        theta = R.shaft_angle(runs["piston"].t, runs["piston"]["speed"])
        rev = np.floor(theta / (2 * np.pi)).astype(int)
        means, p2p = [], []
        for k in np.unique(rev)[1:-1]:  # whole revolutions only
            sel = rev == k
            x, y = runs["piston"]["p_out"][sel], runs["ripple"]["p_out"][sel]
            means.append((y.mean() - x.mean()) / 1e5)
            p2p.append(np.ptp(y) / np.ptp(x) - 1)
        out[name] = {"duration_s": data["duration"], "output_rate_hz": rate,
                     "revolution_mean_error_bar_max": float(np.max(np.abs(means))),
                     "revolution_peak_to_peak_error_max": float(np.max(np.abs(p2p))),
                     "revolution_peak_to_peak_error_p95": float(np.percentile(np.abs(p2p), 95)),
                     "wall_s": wall, "speed_ratio": wall["piston"] / wall["ripple"],
                     "real_time_factor": {f: data["duration"] / w for f, w in wall.items()}}
        print(f"  {name}: revolution means within {out[name]['revolution_mean_error_bar_max']:.2f} bar, "
              f"peak-to-peak within {100 * out[name]['revolution_peak_to_peak_error_max']:.1f} % "
              f"(95 % of revolutions within {100 * out[name]['revolution_peak_to_peak_error_p95']:.1f} %); "
              f"piston {wall['piston']:.1f} s, ripple {wall['ripple']:.2f} s", flush=True)
    return out


def speed_run(seed: int, rate: float, duration: float = 60.0) -> dict:
    """Wall seconds of one sampled flight (the v3 envelope's mission distribution) at
    mean-value, ripple and piston fidelity, side by side in this process."""
    from pump_env.sampler import SamplerConfig
    from pump_env.scenarios import from_dict

    scenario = SamplerConfig(duration=duration).sample(seed)
    data = {**scenario.model_dump(mode="json"), "output_rate": rate}
    wall = {}
    for fidelity in ("mean", "ripple", "piston"):
        case = from_dict({**data, "fidelity": fidelity}).case()  # the table is loaded before the clock starts
        t0 = time.perf_counter()
        run = simulate(case)
        wall[fidelity] = time.perf_counter() - t0
        assert run.ok, (fidelity, run.status)
        del run
    out = {"duration_s": duration, "output_rate_hz": rate, "seed": seed, "wall_s": wall,
           "real_time_factor": {f: duration / w for f, w in wall.items()},
           "ripple_against_piston": wall["piston"] / wall["ripple"]}
    print(f"  {duration:g} s flight at {rate / 1e3:g} kHz: real-time factor "
          + ", ".join(f"{f} {v:.1f}" for f, v in out["real_time_factor"].items())
          + f"; ripple {out['ripple_against_piston']:.0f} times piston fidelity", flush=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=20, help="steady points drawn over the envelope")
    parser.add_argument("--workers", type=int, default=2, help="processes building the table, if it is built")
    parser.add_argument("--seed", type=int, default=0, help="seed of the steady points")
    parser.add_argument("--wear-points", type=int, default=20, help="steady points with one worn piston")
    parser.add_argument("--scenarios", nargs="*", default=["rated", "paper-jamming-healthy"])
    parser.add_argument("--rate", type=float, default=50_000.0, help="output rate of the scenario runs [Hz]")
    args = parser.parse_args(argv)
    key = B.table_key(PISTONS, R.DEFAULT_GRID)
    built = not B.table_path(key).is_file()
    t0 = time.perf_counter()
    table = B.table_for(PISTONS, workers=args.workers)
    build = time.perf_counter() - t0
    nodes = int(np.prod([len(a) for a in R.DEFAULT_GRID.axes()]))
    print(f"table {key}: {nodes} nodes, " + (f"built in {build:.0f} s on {args.workers} workers" if built else "cached"))
    from pump_env.versions import MODEL_VERSION

    before = json.loads(RESULT.read_text()) if RESULT.is_file() else {}  # a cached table keeps its build time
    result = {"pistons": PISTONS, "model_version": MODEL_VERSION, "table_key": key, "nodes": nodes,
              "grid": {name: list(axis) for name, axis in zip(("pressures", "swash_angles", "speeds", "temperatures"),
                                                              R.DEFAULT_GRID.axes())},
              "build": {"wall_s": build, "workers": args.workers, "core_s_upper": build * args.workers} if built
              else before.get("build") if before.get("table_key") == key else None,
              "envelope": ENVELOPE, "seed": args.seed}
    print("steady points:")
    result["steady_points"] = steady_points(table, args.points, args.seed)
    wear_key = W.wear_key(table, W.WEAR_GRID)
    wear_built = not W.wear_path(wear_key).is_file()
    t0 = time.perf_counter()
    W.with_wear(table, workers=args.workers)
    wear_build = time.perf_counter() - t0
    runs = int(np.prod(table.wear.coefficients.shape[:6]))
    print(f"wear table {wear_key}: {runs} runs, "
          + (f"built in {wear_build:.0f} s on {args.workers} workers" if wear_built else "cached"))
    result["wear_table"] = {"key": wear_key, "runs": runs, "levels_um": [v * 1e6 for v in W.LEVELS],
                            "grid": {name: list(axis) for name, axis in zip(
                                ("pressures", "swash_angles", "speeds", "temperatures"), W.WEAR_GRID.axes())},
                            "build": {"wall_s": wear_build, "workers": args.workers,
                                      "core_s_upper": wear_build * args.workers} if wear_built
                            else before.get("wear_table", {}).get("build")
                            if before.get("wear_table", {}).get("key") == wear_key else None}
    print("one worn piston:")
    result["wear_points"] = wear_points(table, args.wear_points, args.seed)
    print("built-in scenarios:")
    result["scenarios"] = builtin_runs(args.scenarios, args.rate)
    print("speed:")
    result["speed"] = speed_run(args.seed, args.rate)
    RESULT.parent.mkdir(exist_ok=True)
    tmp = RESULT.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(RESULT)
    print(f"wrote {RESULT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
