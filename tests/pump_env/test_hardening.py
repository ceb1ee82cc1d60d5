"""Misuse of the environments is a clear error, never a crash or a silent wrong answer."""

import gymnasium as gym
import numpy as np
import pytest

import pump_env  # noqa: F401


def _vec(n=2):
    return gym.make_vec("PumpHealth/Detect-v1", num_envs=n, vectorization_mode="vector_entry_point",
                        sampler={"duration": 1.0})


def test_vector_step_before_reset_is_refused():
    with pytest.raises(RuntimeError, match="before reset"):
        _vec().step(np.zeros(2, dtype=np.int64))


@pytest.mark.parametrize("actions, message", [
    (np.array([0.99, 1.99]), "whole numbers"),
    (np.zeros(3, dtype=np.int64), r"expected \(2,\)"),
    (np.zeros((2, 1), dtype=np.int64), r"expected \(2,\)"),
    (np.array([0, 2]), "lie in 0 .. 1"),
])
def test_vector_actions_are_checked(actions, message):
    venv = _vec()
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        venv.step(actions)
    venv.step(np.array([0.0, 1.0]))  # whole floats are fine


def test_maintain_with_too_few_channels_is_refused():
    with pytest.raises(ValueError, match="Maintain needs at least 4"):
        gym.make("PumpHealth/Maintain-v1", channels=["p_out"])


@pytest.mark.parametrize("data, message", [
    ({"duration": 10.0, "load_opening": {"kind": "sweep-and-pulse", "low": 0.0, "high": 1.0, "sweep_time": 5.0,
                                         "pulse_period": 0.001, "pulse_width": 0.0005, "pulse_end": 1000.0}},
     "pulses .* at most 10000 allowed"),
    ({"duration": 10.0, "faults": [{"kind": "jamming", "episodes": [
        {"start": 0.001 * i, "duration": 0.0005, "severity": 0.5} for i in range(20000)]}]},
     "at most 10000 items"),
])
def test_a_tiny_file_cannot_demand_unbounded_work(data, message):
    from pump_env import scenarios

    with pytest.raises(scenarios.ScenarioError, match=message):  # refused before building anything
        scenarios.from_dict(data)
