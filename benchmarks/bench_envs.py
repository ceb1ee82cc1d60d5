"""Environment throughput over full episodes, every configuration side by side in one run.

A random policy that alarms with probability 5 % per step drives ``PumpHealth/Detect-v3``
on the train split's sampler (60 s episodes), so episodes end and reset all the time, as
in training. Measured, in env steps (sub-env steps) per second:

* the scalar env (``gym.make``), resets included;
* the native vector env at N = 1, 64, 256, 1024, with 1 and 2 threads;
* gymnasium's ``SyncVectorEnv`` of scalar envs beside it (N = 1, 64, 256, 1 thread);
* replay mode (``episodes=`` a dataset file of recorded episodes, N = 256);
* stable-baselines3 PPO (default ``MlpPolicy``) learning on :class:`pump_env.sb3.PumpVecEnv`
  (N = 16, 2 threads), the steps/s of ``learn``;
* the t = 0 steady state of one pump and a whole reset of one sub-env, in microseconds
  (median of 200, best of 3 rounds).

Prints and writes JSON (default ``benchmarks/results/envs.json``), the numbers the README's
speed section quotes (a test checks the README against this file).

Usage: ``python benchmarks/bench_envs.py [--seconds 3] [--json PATH]``
"""

from __future__ import annotations

import argparse
import pathlib
import platform
import tempfile
import time

import gymnasium as gym
import numba
from results_file import write_results
import numpy as np

import pump_env  # noqa: F401
from pump_env.benchmark.suites import suite

ENV_ID = "PumpHealth/Detect-v3"
SPLIT = suite("detect-v2").split("train")
ALARM_P = 0.05


def _vector_rate(venv, n: int, seconds: float, seed: int = 0) -> float:
    """Env steps/s of a vector env under the random 5 %-alarm policy, after a warm-up."""
    rng = np.random.default_rng(seed)
    venv.reset(seed=seed)
    for _ in range(3):
        venv.step((rng.random(n) < ALARM_P).astype(np.int64))
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        venv.step((rng.random(n) < ALARM_P).astype(np.int64))
        steps += n
    return steps / (time.perf_counter() - t0)


def _scalar_rate(seconds: float) -> float:
    env = gym.make(ENV_ID, **SPLIT.env_kwargs())
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        _, _, term, trunc, _ = env.step(int(rng.random() < ALARM_P))
        steps += 1
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def _reset_us(repeats: int = 200, rounds: int = 3) -> dict:
    """Microseconds of one steady-state solve and of one sub-env reset: the median of
    ``repeats`` in each of ``rounds`` rounds, the best round (a shared machine's background
    load only ever adds time)."""
    best = None
    for _ in range(rounds):
        got = _reset_round(repeats)
        best = got if best is None else {k: min(best[k], got[k]) for k in got}
    return best


def _reset_round(repeats: int) -> dict:
    from dynamics.layout import parameter_vector
    from dynamics.compiled import tolerances
    from dynamics.equilibrium import steady_states

    env = gym.make(ENV_ID, **SPLIT.env_kwargs()).unwrapped
    env.reset(seed=0)
    resets, solves = [], []
    for k in range(repeats):
        t0 = time.perf_counter()
        _, info = env.reset(seed=k)
        resets.append(time.perf_counter() - t0)
        case = env._episodes.batch.scenarios[0].case()
        u0 = np.array([[s(0.0) for s in case.channel_signals()]])
        p = parameter_vector(case.parameters)[None]
        t0 = time.perf_counter()
        steady_states(p, u0, *tolerances())
        solves.append(time.perf_counter() - t0)
    return {"reset_us": 1e6 * float(np.median(resets)), "steady_state_us": 1e6 * float(np.median(solves))}


def _ppo_rate(timesteps: int) -> float:
    from stable_baselines3 import PPO

    from pump_env.sb3 import PumpVecEnv

    venv = PumpVecEnv(ENV_ID, num_envs=16, seed=0, **SPLIT.env_kwargs())
    model = PPO("MlpPolicy", venv, n_steps=128, seed=0, verbose=0)
    model.learn(2048)  # warm up
    t0 = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    return timesteps / (time.perf_counter() - t0)


def _replay_rate(seconds: float, episodes: int = 64, n: int = 64, alarm_p: float = ALARM_P) -> dict:
    """Replay of ``episodes`` recorded train episodes by a vector env of ``n`` sub-envs,
    each finished sub-env reset at once to the next recorded episode (resets included);
    ``alarm_p`` 0 is a monitoring pass over whole episodes (a classifier's data loader)."""
    from gymnasium.vector import AutoresetMode

    from pump_env.datasets import write_dataset

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        path = write_dataset("detect-v2", "train", pathlib.Path(tmp) / "train.h5", workers=2,
                             limit=episodes, progress=False)
        written = time.perf_counter() - t0
        venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                            autoreset_mode=AutoresetMode.DISABLED, episodes=str(path))
        seeds = list(SPLIT.seeds)[:episodes]
        rng = np.random.default_rng(0)
        venv.reset(seed=[seeds[i % episodes] for i in range(n)])
        nxt, steps, t0 = n, 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            _, _, term, trunc, _ = venv.step((rng.random(n) < alarm_p).astype(np.int64))
            steps += n
            done = term | trunc
            if done.any():
                batch = [seeds[(nxt + i) % episodes] for i in range(n)]
                nxt += n
                venv.reset(seed=batch, options={"reset_mask": done})
        return {"num_envs": n, "steps_per_s": steps / (time.perf_counter() - t0),
                "dataset_episodes": episodes, "dataset_write_s": written}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="timed seconds per configuration")
    parser.add_argument("--ppo-timesteps", type=int, default=8192)
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "envs.json"))
    args = parser.parse_args(argv)
    from pump_env.versions import MODEL_VERSION

    result = {"model_version": MODEL_VERSION, "env_id": ENV_ID,
              "policy": f"random, alarm probability {ALARM_P} per step",
              "machine": platform.processor() or platform.machine(), "native": [], "sync": []}
    numba.set_num_threads(1)
    result.update(_reset_us())
    print(f"steady state {result['steady_state_us']:.0f} us, whole reset {result['reset_us']:.0f} us (1 thread)")
    result["scalar_steps_per_s"] = _scalar_rate(args.seconds)
    print(f"scalar env: {result['scalar_steps_per_s']:.0f} env steps/s")
    for threads in (1, 2):
        numba.set_num_threads(threads)
        for n in (1, 64, 256, 1024):
            venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **SPLIT.env_kwargs())
            rate = _vector_rate(venv, n, args.seconds)
            result["native"].append({"num_envs": n, "threads": threads, "steps_per_s": rate})
            print(f"native N = {n:5d}, {threads} thread(s): {rate:9.0f} env steps/s")
    numba.set_num_threads(1)
    for n in (1, 64, 256):
        venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync", **SPLIT.env_kwargs())
        rate = _vector_rate(venv, n, args.seconds)
        result["sync"].append({"num_envs": n, "threads": 1, "steps_per_s": rate})
        print(f"SyncVectorEnv N = {n:5d}, 1 thread: {rate:9.0f} env steps/s")
    result["replay"] = _replay_rate(args.seconds)
    print(f"replay N = {result['replay']['num_envs']}: {result['replay']['steps_per_s']:.0f} env steps/s "
          f"({result['replay']['dataset_episodes']} episodes recorded in "
          f"{result['replay']['dataset_write_s']:.1f} s, 2 workers)")
    result["replay_monitoring"] = _replay_rate(args.seconds, alarm_p=0.0)
    print(f"replay, monitoring only: {result['replay_monitoring']['steps_per_s']:.0f} env steps/s")
    numba.set_num_threads(2)
    result["ppo_learn_steps_per_s"] = _ppo_rate(args.ppo_timesteps)
    print(f"PPO learn, N = 16, 2 threads: {result['ppo_learn_steps_per_s']:.0f} env steps/s")
    write_results(args.json, result)
    return result


if __name__ == "__main__":
    main()
