"""Constrained PPO for Detect (PPO-Lagrangian): the multiplier of the false-alarm budget,
the reward the policy learns from, and the training path through Detect-v4's cost."""

import numpy as np
import pytest

from agents.rl import CostMultiplier, lagrangian_env, train_ppo

HOUR = 36_000  # decision steps of 0.1 s in a flight hour


def test_the_multiplier_rises_over_budget_falls_under_it_and_never_goes_negative():
    m = CostMultiplier(budget=0.1, lr=2.0)
    cost = np.zeros(HOUR)
    cost[[5, 500, 9000]] = 1.0  # 3 false alarms in one flight hour
    assert np.array_equal(m.shaped(np.ones(HOUR), cost), np.ones(HOUR))  # λ is 0 until the first update
    assert m.update() == pytest.approx(2.0 * (3.0 - 0.1))
    shaped = m.shaped(np.ones(4), np.array([0.0, 1.0, 0.0, 0.0]))
    assert np.allclose(shaped, np.array([1.0, 1.0 - 5.8, 1.0, 1.0]) / 6.8)  # (r − λ·cost) / (1 + λ)
    m.update()  # that rollout: 1 false alarm in 0.4 s, far over budget
    assert m.history[-1][0] == pytest.approx(1 / (4 * 0.1 / 3600)) and m.value > 5.8
    quiet = CostMultiplier(budget=0.1, lr=1.0, initial=0.25)
    for _ in range(5):
        quiet.shaped(np.zeros(HOUR), np.zeros(HOUR))
        quiet.update()
    assert [round(v, 6) for _, v in quiet.history] == [0.15, 0.05, 0.0, 0.0, 0.0]
    idle = CostMultiplier(0.1, initial=3.0)
    assert idle.update() == 3.0 and idle.history == []  # no steps, no step of λ


def test_the_proportional_term_follows_the_windowed_rate_down_at_once():
    """PID Lagrangian's P term over a window of rollouts: λ = I + kp·ē with ē the false
    alarms per flight hour of the last ``window`` rollouts less the budget; the integral
    sums each rollout's own error once."""
    m = CostMultiplier(budget=1.0, lr=0.5, kp=10.0, window=3)
    busy = np.zeros(HOUR)
    busy[:7] = 1.0  # 7 false alarms in one flight hour
    m.shaped(np.zeros(HOUR), busy)
    assert m.update() == pytest.approx(0.5 * 6.0 + 10.0 * 6.0)
    for expected_rate in (7.0 / 2, 7.0 / 3, 0.0):  # quiet hours fill the window, then push the busy one out
        m.shaped(np.zeros(HOUR), np.zeros(HOUR))
        m.update()
        assert m.history[-1][0] == pytest.approx(expected_rate)
    integral = 0.5 * (6.0 - 1.0 - 1.0 - 1.0)
    assert m.integral == pytest.approx(integral) and m.value == 0.0  # under budget: I − kp·1 < 0, floored
    with pytest.raises(ValueError, match="multiplier window 0: give a whole number of rollouts, 1 .. 10000"):
        CostMultiplier(1.0, window=0)
    clipped = CostMultiplier(budget=1.0, lr=0.5, max_error=2.0)  # anti-windup: 6 over budget counts as 2
    clipped.shaped(np.zeros(HOUR), busy)
    assert clipped.update() == pytest.approx(0.5 * 2.0)
    with pytest.raises(ValueError, match="multiplier max error 0.0: give a number > 0"):
        CostMultiplier(1.0, max_error=0.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"budget": -1.0}, "cost budget -1.0: give a finite number >= 0"),
    ({"budget": 0.1, "lr": float("inf")}, "multiplier lr inf"),
    ({"budget": 0.1, "initial": True}, "initial multiplier True"),
])
def test_bad_multiplier_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CostMultiplier(**kwargs)


def test_the_wrapped_env_pays_the_reward_less_the_multiplier_times_the_false_alarms():
    """On Detect-v4 with false alarms priced in the cost alone, the reward the policy sees
    is the env's reward less λ per false alarm (``info["cost"]``), over 1 + λ, step for step."""
    from pump_env.envs import env_id
    from pump_env.sb3 import PumpVecEnv

    kwargs = {"sampler": {"duration": 3.0, "p_healthy": 1.0}, "false_alarm_cost": 0.0}
    plain, wrapped = (PumpVecEnv(env_id("detect"), num_envs=2, seed=4, **kwargs) for _ in range(2))
    m = CostMultiplier(budget=0.1, initial=7.0)
    wrapped = lagrangian_env(wrapped, m)
    plain.reset(), wrapped.reset()
    seen = 0.0
    for k in range(6):
        actions = np.array([k % 2, 1])  # sub-env 0 raises every other step, sub-env 1 once
        plain.step_async(actions), wrapped.step_async(actions)
        (_, r0, _, i0), (_, r1, _, _) = plain.step_wait(), wrapped.step_wait()
        cost = np.array([i["cost"] for i in i0])
        assert np.allclose(r1, (r0 - 7.0 * cost) / 8.0)
        seen += cost.sum()
    assert seen == 4.0  # healthy flights: raises at steps 1, 3, 5 and one at step 0


@pytest.mark.slow
def test_constrained_ppo_trains_on_detect_v4_and_moves_its_multiplier(tmp_path):
    from pump_env.benchmark.suites import suite
    from pump_env.envs import env_id

    split = suite("detect-v3").split("quick")
    m = CostMultiplier(budget=0.1)
    train_ppo(env_id("detect"), {**split.env_kwargs(), "false_alarm_cost": 0.0}, 4096, num_envs=8,
              out=tmp_path / "ppo.zip", progress=False, multiplier=m)
    assert len(m.history) == 2  # 2 rollouts of 8 x 256 steps
    (rate, value), (rate2, value2) = m.history
    assert rate > 100 and value == pytest.approx(0.01 * (rate - 0.1))  # an untrained policy flickers
    assert value2 == pytest.approx(max(0.0, value + 0.01 * (rate2 - 0.1)))
    assert (tmp_path / "ppo.zip").is_file()
    with pytest.raises(ValueError, match="a false-alarm budget needs PumpHealth/Detect-v4"):
        train_ppo("PumpHealth/Detect-v3", split.env_kwargs(), 256, num_envs=2, progress=False, multiplier=m)


def test_the_cli_refuses_a_budget_outside_detect_or_out_of_range():
    from types import SimpleNamespace

    from agents.rl import train_command

    base = dict(split="quick", timesteps=16, seed=0, out="x.zip", features=None, false_alarm_cost=0.0)
    with pytest.raises(ValueError, match="--cost-budget is for Detect suites"):
        train_command(SimpleNamespace(suite="diagnose-v3", cost_budget=0.1, **base))
    with pytest.raises(ValueError, match=r"--cost-budget 0.0: allowed \(0, 100\]"):
        train_command(SimpleNamespace(suite="detect-v3", cost_budget=0.0, **base))
