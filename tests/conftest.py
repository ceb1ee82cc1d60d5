"""Shared fixtures: simulations used by several tests are run once per session."""

from __future__ import annotations

import pytest

from dynamics.simulator import simulate
from pump_env import scenarios


@pytest.fixture(scope="session")
def builtin_run():
    """``builtin_run(name)`` -> the trajectory of a built-in scenario (cached)."""
    cache = {}

    def run(name: str):
        if name not in cache:
            cache[name] = simulate(scenarios.builtin(name).case())
        return cache[name]

    return run
