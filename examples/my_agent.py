"""An agent of your own for ``pump-env evaluate``: a factory taking the env id and
returning an object with ``act(obs, info) -> actions`` over a batch of sub-envs.

    pump-env evaluate examples/my_agent.py:make --suite detect-v2 --split quick

This one alarms (Detect) or declares internal leakage (Diagnose) when the mean case-drain
reading of a window passes a fixed multiple of its nominal value. ``obs`` is
(N, window, channels), scaled by each channel's nominal value (default channels:
p_out, p_case, q_case, speed, oil_temperature); ``info`` holds the step labels as arrays (do not use them
to act: they are the ground truth).
"""

from __future__ import annotations

import numpy as np

from pump_env.envs import task_of

Q_CASE = 2  # column of the case-drain reading in the default channels
LIMIT = 1.6  # times nominal


class CaseDrainAgent:
    def __init__(self, env_id: str):
        self.declare = 1 if task_of(env_id) == "detect" else 3  # Diagnose: class 3, internal-leakage

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        high = obs[:, :, Q_CASE].mean(axis=1) > LIMIT
        return np.where(high, self.declare, 0).astype(np.int64)


def make(env_id: str) -> CaseDrainAgent:
    return CaseDrainAgent(env_id)
