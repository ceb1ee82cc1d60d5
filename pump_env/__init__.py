"""pump-env: scenarios, sensors, Gymnasium environments, benchmark and CLI for pump health.

Built on :mod:`dynamics` (the pump simulator) and :mod:`faults` (fault models). Importing
``pump_env`` registers the environments ``PumpHealth/Detect-v4``,
``PumpHealth/Diagnose-v3`` and ``PumpHealth/Maintain-v2``, each with a natively batched
``vector_entry_point``, ``PumpHealth/Probe-v0`` (active diagnosis on a ground test,
scalar), and the earlier ``PumpHealth/Detect-v3``, ``PumpHealth/Detect-v2`` and
``PumpHealth/Diagnose-v2`` (:data:`pump_env.envs.LEGACY`).

Versions: Detect ``-v4`` prices its rewards like operations (its false alarm priced from
the benchmark's aim, the prices env arguments) and counts false alarms in
``info["cost"]``; Detect and Diagnose ``-v3`` since benchmark v3 (the oil temperature
probe is a fifth default channel, as the suites read; rules unchanged); ``-v2`` since
benchmark v2 (Detect alarms no longer end an episode and are scored per fault event;
Diagnose judges a declaration by the faults present when it is made and charges for time;
five fault classes; Maintain replacement pumps derived from the life's seed); ``-v1`` came
with the second physics revision. The ``-v1`` and ``-v0`` ids are gone, so results of old
rules cannot be mixed with new ones (Gymnasium names the newer version when an old one is
asked for)."""

import gymnasium as _gym

from .envs import env_id as _env_id

__version__ = "0.2.0"

for _name, _module, _id in (("Detect", "monitor", _env_id("detect")), ("Diagnose", "monitor", _env_id("diagnose")),
                            ("Maintain", "maintain", _env_id("maintain")),
                            ("DetectV2", "monitor", "PumpHealth/Detect-v2"),
                            ("DetectV3", "monitor", "PumpHealth/Detect-v3"),
                            ("DiagnoseV2", "monitor", "PumpHealth/Diagnose-v2")):
    if _id not in _gym.registry:
        _gym.register(id=_id, entry_point=f"pump_env.envs.{_module}:{_name}Env",
                      vector_entry_point=f"pump_env.vector:{_name}VectorEnv",
                      max_episode_steps=None)
if _env_id("probe") not in _gym.registry:  # scalar: gym.make_vec(..., vectorization_mode="sync")
    _gym.register(id=_env_id("probe"), entry_point="pump_env.envs.probe:ProbeEnv", max_episode_steps=None)
