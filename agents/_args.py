"""Checks shared by the baselines' constructors: the task an agent is for, and the number
a ``NAME=VALUE`` spec passes (a string from the command line)."""

from __future__ import annotations

import math

from pump_env.envs import task_of


def require_task(env_id: str, task: str, name: str) -> None:
    """Refuse to build the agent ``name`` for an env of another task than ``task``."""
    if task_of(env_id) != task:
        raise ValueError(f"{name} is a {task.capitalize()} baseline, not for {env_id}")


def number_arg(value, what: str, unit: str, low: float = 0.0, above: bool = False) -> float:
    """``value`` (a number, or its text from ``NAME=VALUE``) as a finite float >= ``low``
    (> ``low`` with ``above``); a clear error naming ``what`` otherwise."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: give a number of {unit}, got {value!r}") from None
    if not math.isfinite(x) or x < low or (above and x == low):
        raise ValueError(f"{what} = {x:g} {unit}: must be {'>' if above else '>='} {low:g} {unit}")
    return x
