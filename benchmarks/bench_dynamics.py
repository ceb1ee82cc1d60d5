"""Speed of the compiled pump model, measured side by side in one run.

Prints and writes JSON (default ``benchmarks/results/dynamics.json``):

* real-time factor (simulated seconds per wall second) of one pump on one thread, the
  whole ``simulate`` call (t = 0 steady state included), for every built-in scenario and
  for 60 s flight episodes, healthy and with jams (median over seeds);
* a batch of 64 jammed flights with 1 and 2 threads, aggregate real-time factor;
* the speed ratio against the scipy Radau reference (rtol 1e-8) on ``paper-jamming``;
* at piston fidelity (9 pistons), the rated point and healthy 60 s flights;
* with ``--baseline DIR`` (a checkout of an earlier commit, e.g. ``git worktree add DIR
  <commit>``), the same measurements of that checkout's model side by side: this script
  runs in child processes that import the baseline's tree or ours (each with a kernel
  cache of its own), first once whole for each, then each one-pump row again for
  ``--rounds`` rounds (default 3), alternating between the two models a row at a time,
  so that both see the machine of the same minute; each row keeps its best run (a shared
  machine only ever slows a run down). The baseline's rows go under ``baseline``.

Usage: ``python benchmarks/bench_dynamics.py [--repeats N] [--seeds N] [--json PATH]
[--baseline DIR [--rounds N]]``
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numba
from results_file import write_results

from dynamics.reference import solve_reference
from dynamics.simulator import simulate, simulate_batch
from pump_env import scenarios
from pump_env.envs.monitor import at_piston_fidelity
from pump_env.sampler import SamplerConfig

FLIGHTS = {
    "flight-healthy": SamplerConfig(duration=60.0, families=("flight",), p_healthy=1.0),
    "flight-jammed": SamplerConfig(duration=60.0, families=("flight",), p_healthy=0.0,
                                   fault_weights={"jamming": 1.0}, jam_rate=0.3),
}


def _timed(fn, repeats: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def _factor(case, repeats: int) -> dict:
    wall, traj = _timed(lambda: simulate(case), repeats)
    return {"real_time_factor": case.duration / wall, "wall_s": wall, "steps": traj.steps,
            "rejected": traj.rejected, "us_per_step": 1e6 * wall / max(traj.steps + traj.rejected, 1)}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seeds", type=int, default=5, help="flight episodes per kind")
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "dynamics.json"))
    parser.add_argument("--baseline", help="a checkout of the previous model, measured side by side")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds of each one-pump row with --baseline")
    parser.add_argument("--rows", help=argparse.SUPPRESS)  # a child's one-pump rows, comma-separated
    args = parser.parse_args(argv)
    if args.baseline:
        result = _side_by_side(pathlib.Path(args.baseline), args)
    else:
        result = _measure(args)
    write_results(args.json, result)
    return result


def _one_pump_rows(args, names) -> dict:
    """The one-pump rows ``names`` (built-in scenarios, :data:`FLIGHTS`) of this tree's model."""
    out = {}
    for name in names:
        if name in FLIGHTS:
            rows = [_factor(FLIGHTS[name].sample(seed).case(), max(1, args.repeats // 2))
                    for seed in range(args.seeds)]
            factor = statistics.median(r["real_time_factor"] for r in rows)
            out[name] = {"real_time_factor": factor, "seeds": args.seeds,
                         "steps_median": statistics.median(r["steps"] for r in rows)}
            print(f"{name:24s} {factor:8.0f} x real time  (median of {args.seeds} 60 s episodes)")
        else:
            out[name] = row = _factor(scenarios.builtin(name).case(), args.repeats)
            print(f"{name:24s} {row['real_time_factor']:8.0f} x real time  ({row['steps']} steps, "
                  f"{row['us_per_step']:.2f} us/step)")
    return out


def _measure(args) -> dict:
    """Every row of this tree's model (the one-pump rows ``args.rows`` alone, if given),
    measured in this process."""
    numba.set_num_threads(1)
    simulate(scenarios.builtin("rated").case())  # compile or load the cached kernels
    from pump_env.versions import MODEL_VERSION

    result = {"model_version": MODEL_VERSION, "machine": platform.processor() or platform.machine(),
              "threads": 1}
    if args.rows:
        result["scenarios"] = _one_pump_rows(args, args.rows.split(","))
        return result
    result["scenarios"] = _one_pump_rows(args, list(scenarios.builtin_names()) + list(FLIGHTS))

    batch = [FLIGHTS["flight-jammed"].sample(seed).case() for seed in range(64)]
    result["batch"] = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        wall, _ = _timed(lambda: simulate_batch(batch), 1)
        result["batch"].append({"size": 64, "threads": threads, "real_time_factor_aggregate": 64 * 60.0 / wall})
        print(f"batch of 64 jammed flights, {threads} thread(s): {64 * 60.0 / wall:8.0f} x real time (aggregate)")
    numba.set_num_threads(1)

    # piston fidelity, 9 pistons: the rated point and healthy flights (run-in included)
    simulate(at_piston_fidelity(scenarios.builtin("rated"), 9).case())  # compile or load
    rated = _factor(at_piston_fidelity(scenarios.builtin("rated"), 9).case(), args.repeats)
    rows = [_factor(at_piston_fidelity(FLIGHTS["flight-healthy"].sample(seed), 9).case(), 1)
            for seed in range(max(1, args.seeds // 2))]
    result["piston"] = {"pistons": 9, "rated": rated, "flight-healthy": {
        "real_time_factor": statistics.median(r["real_time_factor"] for r in rows), "seeds": len(rows),
        "steps_median": statistics.median(r["steps"] for r in rows)}}
    print(f"piston fidelity, rated         {rated['real_time_factor']:8.1f} x real time  ({rated['steps']} steps, "
          f"{rated['us_per_step']:.2f} us/step)")
    print(f"piston fidelity, flight-healthy {result['piston']['flight-healthy']['real_time_factor']:7.1f} x real time")

    case = scenarios.builtin("paper-jamming").case()
    t0 = time.perf_counter()
    ref = solve_reference(case, rtol=1e-8)
    wall_ref = time.perf_counter() - t0
    ratio = wall_ref / result["scenarios"]["paper-jamming"]["wall_s"]
    result["reference"] = {"method": "Radau", "rtol": 1e-8, "wall_s": wall_ref, "status": ref.status,
                           "speed_ratio_compiled_vs_reference": ratio}
    print(f"Radau rtol 1e-8 on paper-jamming: {wall_ref:.1f} s, the compiled integrator is {ratio:.0f}x faster")
    return result


def _child(tree: pathlib.Path, cache: pathlib.Path, args, rows: str | None = None) -> dict:
    """This script's measurements of the model in ``tree`` (its one-pump ``rows`` alone, if
    given), in a process that imports it."""
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "rows.json"
        env = {**os.environ, "PYTHONPATH": str(tree), "PUMP_ENV_CACHE": str(cache)}
        command = [sys.executable, str(pathlib.Path(__file__).resolve()), "--repeats", str(args.repeats),
                   "--seeds", str(args.seeds), "--json", str(out)] + (["--rows", rows] if rows else [])
        subprocess.run(command, cwd=tree, env=env, check=True)
        return json.loads(out.read_text())


def _side_by_side(tree: pathlib.Path, args) -> dict:
    """Today's rows and ``tree``'s: one whole run of each in child processes, then each
    one-pump row again in ``args.rounds`` rounds alternating between the two, a child
    process per row and model, and each row keeps its best run (see the module)."""
    if not (tree / "dynamics" / "simulator.py").is_file():
        raise SystemExit(f"--baseline {tree}: not a checkout of the project (no dynamics/simulator.py)")
    if args.rounds < 1:
        raise SystemExit(f"--rounds {args.rounds}: at least 1")
    cache = pathlib.Path(os.environ.get("PUMP_ENV_CACHE", pathlib.Path.home() / ".cache" / "pump-env"))
    trees = {"baseline": (tree, cache.with_name(cache.name + "-baseline")),
             "ours": (pathlib.Path(__file__).resolve().parent.parent, cache)}
    runs = {who: _child(where, where_cache, args) for who, (where, where_cache) in trees.items()}
    for _ in range(args.rounds):
        for name in runs["ours"]["scenarios"]:
            for who, (where, where_cache) in trees.items():
                row = _child(where, where_cache, args, rows=name)["scenarios"][name]
                if row["real_time_factor"] > runs[who]["scenarios"][name]["real_time_factor"]:
                    runs[who]["scenarios"][name] = row
    result, baseline = runs["ours"], runs["baseline"]
    result["rounds"] = args.rounds + 1
    result["baseline"] = baseline
    for name in ("paper-jamming", "flight-healthy", "flight-jammed"):
        ratio = result["scenarios"][name]["real_time_factor"] / baseline["scenarios"][name]["real_time_factor"]
        print(f"{name}: {ratio:.2f} x the speed of model {baseline['model_version']}")
    return result


if __name__ == "__main__":
    main()
