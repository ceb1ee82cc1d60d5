"""Speed of the compiled pump model, measured side by side in one run.

Prints and writes JSON (default ``benchmarks/results/dynamics.json``):

* real-time factor (simulated seconds per wall second) of one pump on one core for a
  scenario (default ``paper-jamming``), whole ``simulate`` call including the t = 0
  steady-state solve;
* the same for a batch of 64 pumps (jam magnitudes spread over 5 .. 40 N), aggregate;
* the speed ratio against the scipy Radau reference solver (rtol 1e-8) on the scenario.

Usage: ``python benchmarks/bench_dynamics.py [--scenario NAME] [--repeats N] [--json PATH]``
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import statistics
import time

import numba

from dynamics import signals as sg
from dynamics.reference import solve_reference
from dynamics.simulator import simulate, simulate_batch
from pump_env import scenarios


def _timed(fn, repeats: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-jamming")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "dynamics.json"))
    args = parser.parse_args(argv)

    numba.set_num_threads(1)  # one core
    case = scenarios.builtin(args.scenario).case()
    simulate(case)  # compile or load the cached kernels
    wall_one, traj = _timed(lambda: simulate(case), args.repeats)

    cases = []
    for i in range(args.batch):
        c = scenarios.builtin(args.scenario).case()
        c.modulations["compensator.friction.breakaway"] = sg.window(0.5, 0.6, 5.0 + 35.0 * i / max(args.batch - 1, 1))
        cases.append(c)
    wall_batch, batch = _timed(lambda: simulate_batch(cases), max(1, args.repeats // 2))

    t0 = time.perf_counter()
    ref = solve_reference(case, rtol=1e-8)
    wall_ref = time.perf_counter() - t0

    result = {
        "scenario": args.scenario,
        "simulated_s": case.duration,
        "machine": platform.processor() or platform.machine(),
        "threads": 1,
        "single": {"wall_s": wall_one, "real_time_factor": case.duration / wall_one,
                   "steps": traj.steps, "rejected": traj.rejected,
                   "us_per_step": 1e6 * wall_one / max(traj.steps + traj.rejected, 1)},
        "batch": {"size": args.batch, "wall_s": wall_batch,
                  "real_time_factor_aggregate": args.batch * case.duration / wall_batch,
                  "steps_mean": statistics.mean(b.steps for b in batch)},
        "reference": {"method": "Radau", "rtol": 1e-8, "wall_s": wall_ref, "status": ref.status,
                      "speed_ratio_compiled_vs_reference": wall_ref / wall_one},
    }
    print(f"scenario {args.scenario} ({case.duration} s simulated), one thread")
    print(f"  one pump      {wall_one * 1e3:8.1f} ms   real-time factor {result['single']['real_time_factor']:8.1f}"
          f"   ({traj.steps} steps, {result['single']['us_per_step']:.2f} us/step)")
    print(f"  batch of {args.batch:<4d} {wall_batch * 1e3:8.1f} ms   real-time factor "
          f"{result['batch']['real_time_factor_aggregate']:8.1f} (aggregate)")
    print(f"  reference     {wall_ref * 1e3:8.1f} ms   compiled is {result['reference']['speed_ratio_compiled_vs_reference']:.0f}x faster")
    out = pathlib.Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2))
    print(f"wrote {out}")
    return result


if __name__ == "__main__":
    main()
