"""stable-baselines3 PPO policies for Detect and Diagnose, trained through the batched
adapter (:class:`pump_env.sb3.PumpVecEnv`), and their agent for the evaluation runner.

A model is saved as SB3's zip (``PPO.save``); ``ppo=MODEL.zip`` names it to
``pump-env evaluate``. The policy is SB3's ``MlpPolicy`` on the flattened window.

Loading never unpickles: SB3's own ``PPO.load`` rebuilds cloudpickled fields of the zip
(spaces, schedules, the policy class), so a crafted model file could run code. The agent
here reads only the policy weights (``policy.pth``, with ``torch.load(weights_only=True)``,
which refuses anything but tensors) and rebuilds the ``MlpPolicy`` from the env's own
spaces; a zip whose weights do not fit that policy is refused with a clear error.
"""

from __future__ import annotations

import numpy as np


def train_ppo(env_id: str, env_kwargs: dict, timesteps: int, num_envs: int = 8, seed: int = 0,
              out=None, progress: bool = True):
    """Train PPO on ``env_id``; saves to ``out`` if given and returns the model."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    from pump_env.sb3 import PumpVecEnv

    class _Bar(BaseCallback):
        def _on_training_start(self):
            self.bar = tqdm(total=timesteps, desc=f"training ppo on {env_id}", unit="step", disable=not progress)

        def _on_step(self):
            self.bar.update(self.training_env.num_envs)
            return True

        def _on_training_end(self):
            self.bar.close()

    venv = PumpVecEnv(env_id, num_envs=num_envs, seed=seed, **env_kwargs)
    model = PPO("MlpPolicy", venv, n_steps=max(16, 2048 // num_envs), batch_size=256, seed=seed,
                device="cpu", verbose=0)
    model.learn(total_timesteps=timesteps, callback=_Bar())
    if out is not None:  # to exactly ``out`` (SB3 would add .zip), atomically
        import io
        import os
        import pathlib

        buffer = io.BytesIO()
        model.save(buffer)
        out = pathlib.Path(out)
        tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        tmp.write_bytes(buffer.getvalue())
        os.replace(tmp, out)
    return model


class PpoAgent:
    """Runner agent around a saved PPO model (deterministic actions), loaded safely (see
    the module docstring) for the env ``env_id``."""

    def __init__(self, env_id: str, path: str):
        self.policy = load_policy(path, env_id)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        actions, _ = self.policy.predict(obs.reshape(obs.shape[0], -1), deterministic=True)
        return np.asarray(actions, dtype=np.int64)


def train_command(args) -> str:
    """``pump-env train ppo``: train on the suite's split, save to ``--out``; the line to print."""
    from pump_env.benchmark.suites import suite as get_suite

    s = get_suite(args.suite)
    split = s.split(args.split)
    train_ppo(s.env_id, split.env_kwargs(), args.timesteps, seed=args.seed, out=args.out)
    return (f"wrote {args.out} (PPO on {args.suite} [{s.version_hash()}] {args.split}); score it "
            f"with: pump-env evaluate ppo={args.out} --suite {args.suite} --split test")


def load_policy(path, env_id: str):
    """The ``MlpPolicy`` of an SB3 PPO zip for ``env_id``, from its weights alone: the
    observation is the flattened window, its length read from the first layer's weights."""
    import io
    import pathlib
    import zipfile

    import gymnasium as gym
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy

    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"ppo model {str(path)!r}: no such file")
    try:
        with zipfile.ZipFile(path) as archive:
            weights = archive.read("policy.pth")
    except (zipfile.BadZipFile, KeyError, OSError) as err:
        raise ValueError(f"ppo model {str(path)!r}: not an SB3 model zip with policy.pth ({err})") from None
    try:
        state = torch.load(io.BytesIO(weights), map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises UnpicklingError and others for what it refuses
        raise ValueError(f"ppo model {str(path)!r}: policy.pth holds more than tensors; "
                         f"refused ({type(err).__name__})") from None
    from pump_env.envs import task_of
    from pump_env.envs.tasks import TASKS

    first = state.get("mlp_extractor.policy_net.0.weight") if isinstance(state, dict) else None
    if first is None or first.ndim != 2:
        raise ValueError(f"ppo model {str(path)!r}: no MlpPolicy weights in policy.pth")
    n_actions = TASKS[task_of(env_id)].n_actions if task_of(env_id) != "maintain" else 3
    policy = ActorCriticPolicy(gym.spaces.Box(-np.inf, np.inf, (int(first.shape[1]),), np.float32),
                               gym.spaces.Discrete(n_actions), lr_schedule=lambda _: 0.0)
    try:
        policy.load_state_dict(state, strict=True)
    except (RuntimeError, TypeError, AttributeError) as err:
        raise ValueError(f"ppo model {str(path)!r} does not fit the MlpPolicy of {env_id}: {err}") from None
    policy.set_training_mode(False)
    return policy
