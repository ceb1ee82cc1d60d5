"""pump-env: scenarios, sensors, Gymnasium environments, benchmark and CLI for pump health.

Built on :mod:`dynamics` (the pump simulator) and :mod:`faults` (fault models). Importing
``pump_env`` registers the environments ``PumpHealth/Detect-v0`` and
``PumpHealth/Diagnose-v0`` and ``PumpHealth/Maintain-v0``, each with a natively batched
``vector_entry_point``.
"""

import gymnasium as _gym

__version__ = "0.1.0"

for _name, _module in (("Detect", "monitor"), ("Diagnose", "monitor"), ("Maintain", "maintain")):
    _id = f"PumpHealth/{_name}-v0"
    if _id not in _gym.registry:
        _gym.register(id=_id, entry_point=f"pump_env.envs.{_module}:{_name}Env",
                      vector_entry_point=f"pump_env.vector:{_name}VectorEnv",
                      max_episode_steps=None)
