"""PPO's training throughput on the native vector env, recipes side by side in one run.

stable-baselines3 PPO (``MlpPolicy``, on raw windows) learns on
:class:`pump_env.sb3.PumpVecEnv` of ``PumpHealth/Detect-v4`` with the detect-v3 train
split's episodes. Each recipe runs a warm-up of one rollout, then learns
``--timesteps`` env steps; a callback times its two phases apart, so each row says where
the time goes:

* ``rollout``: collecting the rollout (the policy's forward passes and the simulator);
* ``update``: PPO's optimisation of the rollout (its minibatches times its epochs of Adam
  steps).

Recipes (``n_envs`` sub-envs, ``n_steps`` each per rollout, minibatch ``batch``, ``epochs``):
SB3's defaults at 16 sub-envs; the built-in trainer's (``agents.rl.train_ppo``: 8 sub-envs,
2048 steps a rollout, batch 256); and larger minibatches and more sub-envs, which do the
same number of epochs over each sample in fewer, larger Adam steps (what they change in
what PPO learns is not measured here). Each recipe is run with the threads a process gets
by default on 2 cores (torch 2, the simulator's numba batch 2), then with the simulator on
1 and with both on 1, what each of two training processes side by side should take: at
2 + 2 each, two processes put four busy threads on two cores (numba's OpenMP workers spin
between the batch integrator's parallel steps), and each runs several times slower than
alone. A process alone is fastest with the defaults.

Prints and writes JSON (default ``benchmarks/results/ppo-speed.json``).

Usage: ``python benchmarks/bench_ppo.py [--timesteps 32768] [--json PATH]``
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import time

import torch

#: (name, sub-envs, steps per sub-env per rollout, minibatch, epochs)
RECIPES = (
    ("SB3 defaults, 16 sub-envs", 16, 128, 64, 10),
    ("built-in trainer (agents.rl.train_ppo)", 8, 256, 256, 10),
    ("minibatch 1024, 16 sub-envs", 16, 128, 1024, 10),
    ("minibatch 2048, 64 sub-envs", 64, 64, 2048, 10),
    ("minibatch 4096, 64 sub-envs, 5 epochs", 64, 64, 4096, 5),
)
#: The threads each recipe is run with: (torch, numba).
THREADS = ((2, 2), (2, 1), (1, 1))


def measure(n_envs: int, n_steps: int, batch: int, epochs: int, timesteps: int, threads=(2, 2)) -> dict:
    """Env steps per second of PPO's ``learn`` with this recipe on ``threads`` (torch,
    numba), and the seconds spent collecting rollouts and updating."""
    import numba
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    from pump_env.benchmark.suites import suite
    from pump_env.envs import env_id
    from pump_env.sb3 import PumpVecEnv

    class Phases(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rollout = self.update = 0.0
            self._mark = None

        def _on_rollout_start(self):
            now = time.perf_counter()
            if self._mark is not None:
                self.update += now - self._mark  # the update since the last rollout ended
            self._mark = now

        def _on_rollout_end(self):
            now = time.perf_counter()
            self.rollout += now - self._mark
            self._mark = now

        def _on_training_end(self):
            self.update += time.perf_counter() - self._mark  # the last update

        def _on_step(self):
            return True

    torch.set_num_threads(threads[0])
    numba.set_num_threads(threads[1])
    venv = PumpVecEnv(env_id("detect"), num_envs=n_envs, seed=0, **suite("detect-v3").split("train").env_kwargs())
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=batch, n_epochs=epochs, seed=0, device="cpu",
                verbose=0)
    model.learn(n_envs * n_steps)  # warm-up: one rollout and its update
    phases = Phases()
    t0 = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False, callback=phases)
    wall = time.perf_counter() - t0
    done = model.num_timesteps - n_envs * n_steps
    return {"n_envs": n_envs, "n_steps": n_steps, "batch_size": batch, "n_epochs": epochs, "torch_threads": threads[0],
            "numba_threads": threads[1], "env_steps_per_s": done / wall, "rollout_s": phases.rollout,
            "update_s": phases.update, "wall_s": wall}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=32_768)
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "ppo-speed.json"))
    args = parser.parse_args(argv)
    if args.timesteps < 4096:
        raise SystemExit(f"--timesteps {args.timesteps}: give at least 4096 (one rollout of the largest recipe)")
    from pump_env.versions import MODEL_VERSION

    result = {"model_version": MODEL_VERSION, "machine": platform.machine(), "recipes": {}}
    for name, *recipe in RECIPES:
        for threads in THREADS:  # side by side, recipe by recipe
            label = f"{name}, threads {threads[0]}+{threads[1]}"
            row = result["recipes"][label] = measure(*recipe, args.timesteps, threads)
            print(f"{label:58s} {row['env_steps_per_s']:6.0f} env steps/s  (rollouts {row['rollout_s']:5.1f} s, "
                  f"updates {row['update_s']:5.1f} s)", flush=True)
    out = pathlib.Path(args.json)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(out)
    print(f"wrote {out}")
    return result


if __name__ == "__main__":
    main()
