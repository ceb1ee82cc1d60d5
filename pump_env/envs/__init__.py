"""The Gymnasium environments: Detect and Diagnose (:mod:`.monitor`) and Maintain
(:mod:`.maintain`), scalar and natively batched (:mod:`pump_env.vector`), and Probe, active
diagnosis on a ground test (:mod:`.probe`, scalar).

:data:`VERSIONS` is the one place the current env ids' versions live, :data:`LEGACY` the
earlier ids still served; :func:`env_id` and :func:`task_of` translate between a task
name and an id.
"""

#: Version suffix of each task's current env id (bumped whenever its observations,
#: rewards or episode rules change, Gymnasium's convention). History in each env's docstring.
VERSIONS = {"detect": "v4", "diagnose": "v3", "maintain": "v2", "probe": "v0"}
TASK_NAMES = tuple(VERSIONS)
#: Earlier ids still registered, each with its task, so results recorded on them stay
#: reproducible: Detect-v3 pays v3's prices (Detect-v4 takes them as arguments, its false
#: alarm priced from the benchmark's aim) and its cost is the supply dip; Detect-v2 and
#: Diagnose-v2 also read the four default channels, not five.
LEGACY = {"PumpHealth/Detect-v2": "detect", "PumpHealth/Diagnose-v2": "diagnose",
          "PumpHealth/Detect-v3": "detect"}


def env_id(task: str) -> str:
    """The current env id of ``task`` (``"detect"`` -> ``"PumpHealth/Detect-v4"``)."""
    if task not in TASK_NAMES:
        raise ValueError(f"task {task!r}: allowed {', '.join(TASK_NAMES)}")
    return f"PumpHealth/{task.capitalize()}-{VERSIONS[task]}"


def task_of(env_id_: str) -> str:
    """The task of a PumpHealth env id, current or :data:`LEGACY`; a clear error for any
    other id."""
    for task in TASK_NAMES:
        if env_id_ == env_id(task):
            return task
    if env_id_ in LEGACY:
        return LEGACY[env_id_]
    raise ValueError(f"env id {env_id_!r}: allowed {', '.join([env_id(t) for t in TASK_NAMES] + list(LEGACY))}")
