"""The Gymnasium environments: Detect, Diagnose and Maintain, scalar and natively batched.

:data:`VERSION` is the one place the env ids' version lives; :func:`env_id` and
:func:`task_of` translate between a task name and its id.
"""

#: Version suffix of every PumpHealth env id (bumped whenever observations, rewards or
#: episode rules change, Gymnasium's convention). History in each env's docstring.
VERSION = "v2"
TASK_NAMES = ("detect", "diagnose", "maintain")


def env_id(task: str) -> str:
    """The env id of ``task`` (``"detect"`` -> ``"PumpHealth/Detect-v2"``)."""
    if task not in TASK_NAMES:
        raise ValueError(f"task {task!r}: allowed {', '.join(TASK_NAMES)}")
    return f"PumpHealth/{task.capitalize()}-{VERSION}"


def task_of(env_id_: str) -> str:
    """The task of a current PumpHealth env id; a clear error for any other id."""
    for task in TASK_NAMES:
        if env_id_ == env_id(task):
            return task
    raise ValueError(f"env id {env_id_!r}: allowed {', '.join(env_id(t) for t in TASK_NAMES)}")
