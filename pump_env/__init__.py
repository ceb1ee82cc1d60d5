"""pump-env: scenarios, sensors, Gymnasium environments, benchmark and CLI for pump health.

Built on :mod:`dynamics` (the pump simulator) and :mod:`faults` (fault models). Importing
``pump_env`` registers the environments ``PumpHealth/Detect-v1`` and
``PumpHealth/Diagnose-v1`` and ``PumpHealth/Maintain-v1``, each with a natively batched
``vector_entry_point``.

Versions: ``-v1`` since the second physics revision (smooth clean-spool friction, fixed
metering edges, relief poppet, case drain law, oil temperature), which changed every
observation; ``-v0`` ids are gone, so results computed on the old physics cannot be mixed
with new ones (Gymnasium names the newer version when an old one is asked for).
"""

import gymnasium as _gym

__version__ = "0.1.0"

for _name, _module in (("Detect", "monitor"), ("Diagnose", "monitor"), ("Maintain", "maintain")):
    _id = f"PumpHealth/{_name}-v1"
    if _id not in _gym.registry:
        _gym.register(id=_id, entry_point=f"pump_env.envs.{_module}:{_name}Env",
                      vector_entry_point=f"pump_env.vector:{_name}VectorEnv",
                      max_episode_steps=None)
