"""stable-baselines3 PPO policies for Detect and Diagnose, trained through the batched
adapter (:class:`pump_env.sb3.PumpVecEnv`), and their agent for the evaluation runner.

A model is saved as SB3's zip (``PPO.save``); ``ppo=MODEL.zip`` names it to
``pump-env evaluate``. The policy is SB3's ``MlpPolicy`` on the flattened window.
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
    if out is not None:
        model.save(out)
    return model


class PpoAgent:
    """Runner agent around a saved PPO model (deterministic actions)."""

    def __init__(self, path: str):
        from stable_baselines3 import PPO

        self.model = PPO.load(path, device="cpu")

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        actions, _ = self.model.predict(obs, deterministic=True)
        return np.asarray(actions, dtype=np.int64)
