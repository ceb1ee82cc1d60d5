"""What the price of a false alarm does to what PPO learns: the README's RL snippet
(stable-baselines3 PPO, ``MlpPolicy`` on the raw windows, ``PumpVecEnv`` of 8 sub-envs,
seed 0, the env's default sampler) trained for the same number of steps on
``PumpHealth/Detect-v3`` (a false alarm costs 1) and on ``PumpHealth/Detect-v4`` (its
default, the benchmark aim's price, 220; and once more with the rewards scaled by SB3's
``VecNormalize``, since PPO clips its whole gradient's norm and a reward of −220 would
grow the value loss past the policy's share), each policy then scored by the benchmark on
detect-v3's ``val`` split (its recording; no test split is read): events detected within
5 s averaged over kinds, false alarms per flight hour, and the share of healthy flights
with one, each with its 95 % interval.

Usage: ``python benchmarks/rl_prices.py [--steps N]`` (default 1 000 000 steps, about ten
minutes a run on 2 cores; the two scorings take a few minutes more). Writes
``benchmarks/results/rl-prices.json`` and keeps the two policies as
``benchmarks/models/ppo-snippet-detect-v3.zip`` and ``-v4.zip`` (gitignored: results only).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))

RESULT = HERE / "results" / "rl-prices.json"
#: run name -> (env id, whether SB3's VecNormalize scales the rewards PPO learns from)
RUNS = {"v3": ("PumpHealth/Detect-v3", False), "v4": ("PumpHealth/Detect-v4", False),
        "v4-normalized": ("PumpHealth/Detect-v4", True)}


def train(env_id: str, steps: int, out: pathlib.Path, normalized: bool = False) -> float:
    """The README snippet's PPO on ``env_id`` for ``steps`` (with ``normalized``, its
    rewards scaled by SB3's running ``VecNormalize``, observations untouched), saved to
    ``out``; wall seconds."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.rl import save_model
    from pump_env.sb3 import PumpVecEnv

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    venv = PumpVecEnv(env_id, num_envs=8, seed=0)
    if normalized:
        venv = VecNormalize(venv, norm_obs=False, norm_reward=True)
    model = PPO("MlpPolicy", venv, device="cpu", verbose=0)
    model.learn(steps, progress_bar=False)
    wall = time.perf_counter() - t0
    out.parent.mkdir(exist_ok=True)
    save_model(model, out)
    return wall


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--only", nargs="*", choices=sorted(RUNS), default=sorted(RUNS),
                        help="runs to (re)do; the others are kept from the results file")
    args = parser.parse_args(argv)
    import leaderboard_v3 as v3

    from pump_env.benchmark.runner import evaluate

    v3.record_split("val")
    runs = json.loads(RESULT.read_text())["runs"] if RESULT.is_file() else {}
    for version in args.only:
        env_id, normalized = RUNS[version]
        model = HERE / "models" / f"ppo-snippet-detect-{version}.zip"
        wall = train(env_id, args.steps, model, normalized)
        print(f"{env_id}: {args.steps} steps in {wall:.0f} s")
        result = evaluate(f"ppo={model}", "detect-v3", "val", num_envs=40, episodes=str(v3.data_file("val")))
        iv = result["intervals"]
        runs[version] = {"env_id": env_id, "rewards_normalized": normalized, "train_steps": args.steps, "train_wall_s": wall,
                         **{k: iv[k] for k in ("detection_rate_mean_over_kinds", "false_alarms_per_flight_hour",
                                                "healthy_episodes_with_false_alarm") if k in iv},
                         "false_alarms": result["metrics"]["false_alarms"],
                         "healthy_flight_hours": result["metrics"]["healthy_flight_hours"]}
        print(json.dumps(runs[version], indent=1))
    from pump_env.envs.tasks import FALSE_ALARM_COST
    from pump_env.versions import MODEL_VERSION

    out = {"model_version": MODEL_VERSION, "split": "detect-v3 val",
           "false_alarm_cost": {"v3": 1.0, "v4": FALSE_ALARM_COST, "v4-normalized": FALSE_ALARM_COST},
           "runs": {k: runs[k] for k in sorted(runs)}}
    RESULT.parent.mkdir(exist_ok=True)
    tmp = RESULT.with_name(f".{RESULT.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(out, indent=1))
    os.replace(tmp, RESULT)
    return out


if __name__ == "__main__":
    main()
