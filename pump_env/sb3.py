"""A stable-baselines3 ``VecEnv`` over the native batched core.

SB3 does not accept Gymnasium vector envs; :class:`PumpVecEnv` runs a
:class:`pump_env.vector.PumpMonitorVectorEnv` in ``SAME_STEP`` autoreset mode and speaks
SB3's protocol: ``dones`` = terminated or truncated, the last observation of a finished
episode in ``info["terminal_observation"]``, truncation in ``info["TimeLimit.truncated"]``;
each info also has the step's ``fault_class`` and ``cost`` (a finished episode's last step's).
stable-baselines3 is imported only here (the ``train`` extra).
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from .vector import VECTOR_ENVS


class PumpVecEnv(VecEnv):
    """``PumpVecEnv("PumpHealth/Detect-v3", num_envs=8, seed=0, **env_kwargs)``."""

    def __init__(self, env_id: str, num_envs: int = 1, seed: int | None = None, **kwargs):
        if env_id not in VECTOR_ENVS:
            raise ValueError(f"env_id {env_id!r}: allowed {', '.join(VECTOR_ENVS)}")
        self.venv = VECTOR_ENVS[env_id](num_envs=num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._seed = seed
        self._actions = None

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed)
        self._seed = None
        return obs

    def step_async(self, actions):
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, reward, terminated, truncated, infos = self.venv.step(self._actions)
        done = terminated | truncated
        out = []
        for i in range(self.num_envs):
            info = {"fault_class": int(infos["fault_class"][i]), "cost": float(infos["cost"][i])}
            if done[i]:
                info["terminal_observation"] = infos["final_obs"][i]
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                info["cost"] = float(infos["final_info"]["cost"][i])  # the step's, not the next reset's
            out.append(info)
        return obs, reward.astype(np.float32), done, out

    def close(self):
        self.venv.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise NotImplementedError("sub-envs of the batched core have no separate methods")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._indices(indices)]

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else indices

    def seed(self, seed=None):
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]


__all__ = ["PumpVecEnv"]
