"""stable-baselines3 PPO policies for Detect and Diagnose, trained through the batched
adapter (:class:`pump_env.sb3.PumpVecEnv`), and their agent for the evaluation runner.

A model is saved as SB3's zip (``PPO.save``); ``ppo=MODEL.zip`` names it to
``pump-env evaluate``. The policy is SB3's ``MlpPolicy`` on the flattened window, or,
trained with ``--features MODEL.skops``, on the standardised engineered features of
:mod:`agents.features` (the healthy map and the standardisation are saved beside the zip
as ``MODEL.zip.features.npz``, plain arrays, and read back without pickle).

Loading never unpickles: SB3's own ``PPO.load`` rebuilds cloudpickled fields of the zip
(spaces, schedules, the policy class), so a crafted model file could run code. The agent
here reads only the policy weights (``policy.pth``, with ``torch.load(weights_only=True)``,
which refuses anything but tensors) and rebuilds the ``MlpPolicy`` from the task's action
space and the width of the first layer; a zip whose weights do not fit that policy is
refused with a clear error.
"""

from __future__ import annotations

import numpy as np

from pump_env.envs import task_of


def feature_env(venv, coef: np.ndarray, running: bool, warmup: int = 256):
    """``venv`` (an SB3 VecEnv of Detect or Diagnose windows) seen through the engineered
    features of :class:`agents.features.FeatureState` (``running`` extremes for Diagnose,
    leaky for Detect), standardised by their mean and
    standard deviation over a ``warmup``-step monitoring rollout (recorded in the wrapper
    as ``mean`` and ``std``, to be saved beside the model)."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecEnvWrapper

    from .features import N_FEATURES, FeatureState

    class FeatureVecEnv(VecEnvWrapper):
        def __init__(self):
            space = gym.spaces.Box(-np.inf, np.inf, (N_FEATURES,), np.float32)
            super().__init__(venv, observation_space=space)
            self.state = FeatureState(coef, running)
            self.mean, self.std = np.zeros(N_FEATURES), np.ones(N_FEATURES)
            rows = [self.state.update(venv.reset().astype(np.float64), np.ones(venv.num_envs, bool))]
            for _ in range(warmup):
                venv.step_async(np.zeros(venv.num_envs, dtype=np.int64))
                obs, _, done, _ = venv.step_wait()
                rows.append(self.state.update(obs.astype(np.float64), done))
            rows = np.concatenate(rows)
            self.mean, self.std = rows.mean(axis=0), np.maximum(rows.std(axis=0), 1e-6)

        def _scaled(self, f):
            return ((f - self.mean) / self.std).astype(np.float32)

        def reset(self):
            obs = self.venv.reset().astype(np.float64)
            return self._scaled(self.state.update(obs, np.ones(self.num_envs, dtype=bool)))

        def step_wait(self):
            obs, reward, done, infos = self.venv.step_wait()
            for i in np.flatnonzero(done):  # the last window of the ended episode, as features
                saved = self.state.snapshot()
                term = obs.copy()
                term[i] = infos[i]["terminal_observation"]
                infos[i]["terminal_observation"] = self._scaled(
                    self.state.update(term.astype(np.float64), np.zeros(self.num_envs, dtype=bool)))[i]
                self.state.restore(saved)
            return self._scaled(self.state.update(obs.astype(np.float64), done)), reward, done, infos

    return FeatureVecEnv()


def train_ppo(env_id: str, env_kwargs: dict, timesteps: int, num_envs: int = 8, seed: int = 0,
              out=None, progress: bool = True, features=None):
    """Train PPO on ``env_id``; saves to ``out`` if given and returns the model. With
    ``features`` (a features model file, for its healthy map) the policy sees the
    standardised engineered features instead of the raw window, and the healthy map and
    the standardisation are saved beside the model as ``OUT.features.npz``."""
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
    if features is not None:
        from .features import load_model

        coef = np.asarray(load_model(features)["coef"])
        venv = feature_env(venv, coef, running=task_of(env_id) == "diagnose")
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
        side = sidecar(out)
        if features is not None:
            side_tmp = side.with_name(f".{side.name}.{os.getpid()}.tmp.npz")
            np.savez(side_tmp, coef=coef, mean=venv.mean, std=venv.std)
            os.replace(side_tmp, side)
        else:
            side.unlink(missing_ok=True)
        os.replace(tmp, out)
    return model


def sidecar(path):
    """The features file saved beside a PPO model trained on engineered features."""
    import pathlib

    path = pathlib.Path(path)
    return path.with_name(path.name + ".features.npz")


class PpoAgent:
    """Runner agent around a saved PPO model (deterministic actions), loaded safely (see
    the module docstring) for the env ``env_id``."""

    def __init__(self, env_id: str, path: str):
        self.policy = load_policy(path, env_id)
        self.features = None
        side = sidecar(path)
        if side.is_file():  # trained on engineered features: compute them the same way
            from .features import FeatureState

            with np.load(side, allow_pickle=False) as f:
                self.mean, self.std = f["mean"], f["std"]
                self.features = FeatureState(f["coef"], running=task_of(env_id) == "diagnose")

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        if self.features is not None:
            first = np.asarray(info["t"]) <= 0.15
            x = (self.features.update(obs.astype(np.float64), first) - self.mean) / self.std
        else:
            x = obs.reshape(obs.shape[0], -1)
        actions, _ = self.policy.predict(x.astype(np.float32), deterministic=True)
        return np.asarray(actions, dtype=np.int64)


def train_command(args) -> str:
    """``pump-env train ppo``: train on the suite's split, save to ``--out``; the line to print."""
    from pump_env.benchmark.suites import suite as get_suite

    s = get_suite(args.suite)
    split = s.split(args.split)
    train_ppo(s.env_id, split.env_kwargs(), args.timesteps, seed=args.seed, out=args.out,
              features=args.features)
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
