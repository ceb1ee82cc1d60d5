"""Environment throughput: the native vector env against gymnasium's SyncVectorEnv of
scalar envs, side by side in one run, at N = 1, 64 and 1024 sub-envs (one thread).

Prints and writes JSON (default ``benchmarks/results/envs.json``): env steps per second
(sub-env steps, i.e. N x vector steps) of each, and their ratio.

Usage: ``python benchmarks/bench_envs.py [--sizes 1 64 1024] [--steps 20] [--json PATH]``
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import gymnasium as gym
import numba
import numpy as np

import pump_env  # noqa: F401
from pump_env.sampler import SamplerConfig

ENV_ID = "PumpHealth/Detect-v1"


def _rate(venv, n: int, steps: int) -> float:
    venv.reset(seed=0)
    venv.step(np.zeros(n, dtype=np.int64))  # warm up
    t0 = time.perf_counter()
    for _ in range(steps):
        venv.step(np.zeros(n, dtype=np.int64))
    return n * steps / (time.perf_counter() - t0)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "envs.json"))
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    sampler = SamplerConfig(duration=60.0)
    rows = []
    for n in args.sizes:
        native = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", sampler=sampler)
        sync = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync", sampler=sampler)
        steps = max(3, args.steps // max(1, n // 64))
        r_native, r_sync = _rate(native, n, steps), _rate(sync, n, steps)
        rows.append({"num_envs": n, "native_steps_per_s": r_native, "sync_steps_per_s": r_sync,
                     "ratio": r_native / r_sync, "vector_steps_timed": steps})
        print(f"N = {n:5d}: native {r_native:10.0f} env steps/s, SyncVectorEnv {r_sync:10.0f}, "
              f"ratio {r_native / r_sync:5.1f}")
        native.close()
        sync.close()
    out = pathlib.Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"env_id": ENV_ID, "threads": 1, "rows": rows}, indent=2))
    print(f"wrote {out}")
    return {"rows": rows}


if __name__ == "__main__":
    main()
