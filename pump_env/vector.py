"""Natively batched vector environments: every sub-env's pump advances in one compiled call.

``gymnasium.make_vec(id, num_envs=N)`` (vector_entry_point mode) builds these. They
support Gymnasium 1.x's three autoreset modes (``metadata["autoreset_mode"]``):
``NEXT_STEP`` (default: the step after an episode ends resets that sub-env and returns
its first observation, ignoring its action), ``SAME_STEP`` (reset at once; the last
observation and info go in ``info["final_obs"]``/``info["final_info"]``) and ``DISABLED``
(call ``reset(options={"reset_mask": mask})``). ``reset(seed=s)`` seeds sub-env i with
s + i, which then equals the scalar env seeded s + i bit for bit. Infos are dicts of
arrays (with ``_key`` masks), never a dict per sub-env.
"""

from __future__ import annotations

import os

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from .envs import LEGACY, env_id
from .envs.maintain import MaintainEnv
from .envs.monitor import DetectEnv, DetectV2Env, DetectV3Env, DiagnoseEnv, DiagnoseV2Env, reset_options


#: Most sub-envs one vector env may hold (each keeps its own input tables and labels).
MAX_ENVS = 65536
#: Memory one monitoring sub-env holds [bytes] at the 1 kHz default output rate (its
#: pump's state, input tables, a minute of labels and the step's windows: 370 kB measured
#: with 1024 sub-envs of Detect-v4), with a margin; the windows grow with the rate.
SUB_ENV_BYTES = 0.5e6


def free_memory() -> float | None:
    """Bytes of memory available to a new allocation: Linux's MemAvailable (free memory
    and the page cache it can reclaim), else the free pages; None where neither is known."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(num_envs: int, output_rate: float = 1000.0) -> None:
    """Refuse ``num_envs`` sub-envs whose buffers would take more than three quarters of
    the memory available (numpy would fail mid-step instead)."""
    free = free_memory()
    if free is None:  # nothing to check against
        return
    need = num_envs * SUB_ENV_BYTES * max(1.0, output_rate / 1000.0)
    if need > 0.75 * free:
        raise ValueError(f"num_envs = {num_envs}: about {need / 2**30:.1f} GiB of sub-env buffers at "
                         f"{output_rate:g} Hz, more than three quarters of the {free / 2**30:.1f} GiB available; "
                         "use fewer sub-envs per process (pump_env.distributed spreads work over processes)")


def _objects(items: list) -> np.ndarray:
    """A 1-D object array holding ``items`` as they are (np.array would stack arrays)."""
    out = np.empty(len(items), dtype=object)
    for i, item in enumerate(items):
        out[i] = item
    return out


class PumpHealthVectorEnv(gym.vector.VectorEnv):
    """Vector version of a scalar PumpHealth env (``scalar``): the same batched episodes."""

    scalar = DetectEnv

    def __init__(self, num_envs: int = 1,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None, **kwargs):
        mode = AutoresetMode(autoreset_mode) if isinstance(autoreset_mode, str) else autoreset_mode
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= MAX_ENVS:
            raise ValueError(f"num_envs = {num_envs}: allowed 1 .. {MAX_ENVS}")
        self.num_envs = int(num_envs)
        sampler = kwargs.get("sampler", kwargs.get("config"))
        rate = sampler.get("output_rate", 1000.0) if isinstance(sampler, dict) else getattr(sampler, "output_rate",
                                                                                              1000.0)
        check_memory(self.num_envs, float(rate) if isinstance(rate, (int, float)) else 1000.0)
        self._ep = self.scalar.make_episodes(self.num_envs, **kwargs)
        self.single_observation_space, self.single_action_space = self._ep.spaces()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.metadata = {"autoreset_mode": mode, "render_modes": []}
        self.render_mode = render_mode
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._was_reset = False

    def _infos(self, members: np.ndarray, cost: np.ndarray) -> dict:
        infos: dict = {}
        for key, value in self._ep.infos(cost).items():
            infos[key] = value
            infos["_" + key] = members.copy()
        return infos

    def _reset_members(self, members: np.ndarray, seeds=None, scenario=None, auto=False) -> np.ndarray:
        for i in np.flatnonzero(members):
            if auto:
                self._ep.autoreset_member(i)
            else:
                self._ep.reset_member(i, None if seeds is None else seeds[i], scenario)
        self._needs_reset[members] = False
        return self._ep.first_observation(np.flatnonzero(members))

    def reset(self, *, seed=None, options=None):
        options = reset_options(options, ("scenario", "reset_mask"))
        mask = np.asarray(options.get("reset_mask", np.ones(self.num_envs, dtype=bool)))
        if mask.shape != (self.num_envs,) or mask.dtype != bool:
            raise ValueError(f"options['reset_mask'] of shape {mask.shape} and type {mask.dtype}: "
                             f"give {self.num_envs} booleans, one per sub-env")
        if seed is None:
            seeds = None
        elif isinstance(seed, (bool, np.bool_)):
            raise ValueError(f"seed {seed!r}: give a non-negative integer or a list of {self.num_envs}, not a bool")
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        elif not isinstance(seed, (list, tuple, np.ndarray)):
            raise ValueError(f"seed {seed!r}: give a non-negative integer or a list of {self.num_envs}")
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list has {len(seeds)} entries for {self.num_envs} sub-envs")
        if seeds is not None and any(isinstance(s, (bool, np.bool_)) or not isinstance(s, (int, np.integer)) or s < 0
                                     for s in seeds):
            raise ValueError(f"seed {seed!r}: seeds must be non-negative integers")
        obs = self._reset_members(mask, seeds, options.get("scenario"))
        self._was_reset = True
        infos = self._infos(mask, np.zeros(self.num_envs))
        infos["scenario"] = _objects([self._ep.record(i) if mask[i] else None
                                      for i in range(self.num_envs)])
        infos["_scenario"] = mask.copy()
        self._last_obs = obs
        return obs, infos

    def step(self, actions):
        if not self._was_reset:
            raise RuntimeError("step() called before reset(): call reset() first")
        raw = np.asarray(actions)
        if raw.shape != (self.num_envs,):
            raise ValueError(f"actions of shape {raw.shape}: expected ({self.num_envs},), one per sub-env")
        if not (np.issubdtype(raw.dtype, np.integer) or (np.issubdtype(raw.dtype, np.floating)
                                                          and np.all(raw == np.round(raw)))):
            raise ValueError(f"actions must be whole numbers in 0 .. {self.single_action_space.n - 1}, "
                             f"got {raw[:4]}")
        actions = raw.astype(np.int64)
        if np.any((actions < 0) | (actions >= self.single_action_space.n)):
            raise ValueError(f"actions must lie in 0 .. {self.single_action_space.n - 1}")
        mode = self.metadata["autoreset_mode"]
        n = self.num_envs
        reset_now = self._needs_reset.copy() if mode == AutoresetMode.NEXT_STEP else np.zeros(n, bool)
        if mode == AutoresetMode.DISABLED and np.any(self._ep.done):
            raise RuntimeError("autoreset is disabled: reset the finished sub-envs with "
                               "reset(options={'reset_mask': mask}) before stepping")
        stepping = ~reset_now
        obs, reward, terminated, truncated, cost = self._ep.step(actions, stepping)
        if reset_now.any():
            obs[reset_now] = self._reset_members(reset_now, auto=True)[reset_now]
        infos = self._infos(np.ones(n, dtype=bool), cost)
        done = terminated | truncated
        if mode == AutoresetMode.SAME_STEP and done.any():
            infos["final_obs"] = _objects([obs[i].copy() if done[i] else None for i in range(n)])
            infos["_final_obs"] = done.copy()
            infos["final_info"] = self._infos(done, cost)
            infos["_final_info"] = done.copy()
            obs[done] = self._reset_members(done, auto=True)[done]
        elif mode == AutoresetMode.NEXT_STEP:
            self._needs_reset = done
        self._last_obs = obs
        return obs, reward.astype(np.float64), terminated, truncated, infos


class DetectVectorEnv(PumpHealthVectorEnv):
    """Vector :class:`pump_env.envs.monitor.DetectEnv` (see the module docstring)."""

    scalar = DetectEnv


class DiagnoseVectorEnv(PumpHealthVectorEnv):
    """Vector :class:`pump_env.envs.monitor.DiagnoseEnv` (see the module docstring)."""

    scalar = DiagnoseEnv


class MaintainVectorEnv(PumpHealthVectorEnv):
    """Vector :class:`pump_env.envs.maintain.MaintainEnv` (see the module docstring)."""

    scalar = MaintainEnv


class DetectV2VectorEnv(PumpHealthVectorEnv):
    """Vector :class:`pump_env.envs.monitor.DetectV2Env` (``PumpHealth/Detect-v2``)."""

    scalar = DetectV2Env


class DetectV3VectorEnv(PumpHealthVectorEnv):
    """Vector :class:`pump_env.envs.monitor.DetectV3Env` (``PumpHealth/Detect-v3``)."""

    scalar = DetectV3Env


class DiagnoseV2VectorEnv(PumpHealthVectorEnv):
    """Vector :class:`pump_env.envs.monitor.DiagnoseV2Env` (``PumpHealth/Diagnose-v2``)."""

    scalar = DiagnoseV2Env


#: The native vector class of each registered id, current and legacy.
VECTOR_ENVS = {env_id("detect"): DetectVectorEnv, env_id("diagnose"): DiagnoseVectorEnv,
               env_id("maintain"): MaintainVectorEnv,
               **dict(zip(LEGACY, (DetectV2VectorEnv, DiagnoseV2VectorEnv, DetectV3VectorEnv)))}
