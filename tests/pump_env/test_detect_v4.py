"""Detect-v4: rewards priced like operations (the false alarm priced from the benchmark's
aim, every price an argument) and false alarms counted in ``info["cost"]``, while the
return stays what the benchmark's metric counts."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pump_env  # noqa: F401  (registers the ids)
from pump_env.benchmark.metrics import score_alarms
from pump_env.benchmark.runner import fault_intervals
from pump_env.envs import env_id, tasks

#: Two jams in 6 s: one raised on 0.3 s in (a hit), one let go (a miss), and a raise
#: between them with no jam in progress (a false alarm).
JAMS = {"base": "rated", "name": "two-jams", "duration": 6.0, "faults": [
    {"kind": "jamming", "episodes": [{"start": 0.5, "duration": 0.3, "severity": 0.5},
                                     {"start": 3.0, "duration": 0.3, "severity": 0.5}]}]}
PLAN = {8: 1, 9: 0, 25: 1, 26: 0}  # decision k at t = 0.1 (k + 1)


def _play(env, scenario=JAMS, plan=PLAN):
    _, info = env.reset(options={"scenario": scenario})
    record, total, costs, alarms, infos = info["scenario"], 0.0, 0.0, [], []
    up = 0
    for k in range(10 * 60):
        action = plan.get(k, up)
        if action and not up:
            alarms.append(round(0.1 * (k + 1), 10))
        up = action
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        costs += info["cost"]
        infos.append(info)
        if terminated or truncated:
            break
    return record, total, costs, alarms, infos


def test_the_current_detect_is_v4_and_v3_stays_registered_for_benchmark_v3():
    from pump_env.benchmark.suites import suite

    assert env_id("detect") == "PumpHealth/Detect-v4"
    assert suite("detect-v3").env_id == "PumpHealth/Detect-v3"
    assert suite("detect-v3").version_hash() == "031dd8e9fc76"  # the recorded v3 results hold


def test_the_default_false_alarm_price_is_the_aims_from_the_training_flights():
    """c = λ·(r + m)·(1 − 0.9) / 0.1, λ the scored fault events per flight hour of
    detect-v3's train split (drawn from its first 2000 scenarios, no simulation): the
    constant is within 5 % of what the flights give."""
    from pump_env.benchmark.suites import suite

    split = suite("detect-v3").split("train")
    events = hours = 0.0
    for seed in list(split.seeds)[:2000]:
        scenario = split.config.sample(seed)
        events += tasks.fault_events(scenario.fault_events(), scenario.duration)[:, 2].sum()
        hours += scenario.duration / 3600.0
    assert events / hours == pytest.approx(tasks.EVENTS_PER_HOUR, rel=0.05)
    prices = tasks.DetectPrices()
    assert prices.false_alarm_cost == pytest.approx(
        tasks.EVENTS_PER_HOUR * (prices.detection_reward + prices.miss_cost) * (1 - tasks.AIM_DETECTION)
        / tasks.AIM_FALSE_ALARMS_PER_HOUR) == 220.0
    assert (prices.miss_cost, prices.detection_reward) == (1.0, 1.0)
    assert tasks.FALSE_ALARM_BUDGET == tasks.AIM_FALSE_ALARMS_PER_HOUR == 0.1


@pytest.mark.parametrize("prices", [{}, {"false_alarm_cost": 0.0}, {"false_alarm_cost": 7.5, "miss_cost": 3.0,
                                                                       "detection_reward": 2.0}])
def test_the_return_is_what_the_metric_counts_at_the_envs_prices(prices):
    """A hit, a false alarm and a miss: the episode's return equals the benchmark's count
    of the same alarms at the same prices, and the false alarm is the cost's only unit."""
    env = gym.make(env_id("detect"), **prices).unwrapped
    record, total, costs, alarms, _ = _play(env)
    at = tasks.DetectPrices(**prices)
    outcome = score_alarms(fault_intervals(record), alarms, record["duration"], prices=at)
    assert (outcome["detected"], outcome["missed"], outcome["false_alarms"]) == (1, 1, 1)
    assert total == pytest.approx(outcome["reward"])
    assert total == pytest.approx(float(tasks.detection_reward(0.4, at)) - at.false_alarm_cost - at.miss_cost)
    assert costs == outcome["false_alarms"] == 1


def test_v3_keeps_its_prices_and_its_supply_cost_which_v4_names_low_supply():
    """The same episode on Detect-v3 pays +hit −1 −1 and its ``cost`` is the supply dip;
    on Detect-v4 that dip is ``low_supply``, step for step, beside the false-alarm cost.
    A cavitating inlet that sags the outlet under 140 bar shows in both."""
    sag = {**JAMS, "inlet_pressure": {"kind": "ramp", "start": 1.0, "end": 1.8, "before": 0.0, "after": -60000.0}}
    r3, total3, _, alarms, infos3 = _play(gym.make("PumpHealth/Detect-v3").unwrapped, sag)
    r4, _, _, _, infos4 = _play(gym.make(env_id("detect")).unwrapped, sag)
    assert r3 == r4
    assert total3 == pytest.approx(score_alarms(fault_intervals(r3), alarms, r3["duration"])["reward"])
    supply3 = [i["cost"] for i in infos3]
    assert [i["low_supply"] for i in infos4] == supply3 and sum(supply3) > 0
    assert "low_supply" not in infos3[0]
    assert [i["cost"] for i in infos4] == [1.0 if round(0.1 * (k + 1), 1) == 2.6 else 0.0 for k in range(len(infos4))]


def test_v4_passes_the_checkers_and_its_vector_env_equals_the_scalar_one_with_prices():
    from stable_baselines3.common.env_checker import check_env as sb3_check

    kwargs = {"sampler": {"duration": 3.0}, "false_alarm_cost": 5.0}
    check_env(gym.make(env_id("detect"), **kwargs).unwrapped, skip_render_check=True)
    sb3_check(gym.make(env_id("detect"), **kwargs).unwrapped, warn=True)
    venv = gym.make_vec(env_id("detect"), num_envs=3, vectorization_mode="vector_entry_point", **kwargs)
    venv.reset(seed=11)
    scalars = [gym.make(env_id("detect"), **kwargs).unwrapped for _ in range(3)]
    for i, env in enumerate(scalars):
        env.reset(seed=11 + i)
    rng = np.random.default_rng(4)
    for _ in range(25):
        actions = (rng.random(3) < 0.3).astype(np.int64)
        _, reward, _, _, info = venv.step(actions)
        for i, env in enumerate(scalars):
            _, r, _, _, inf = env.step(int(actions[i]))
            assert r == reward[i] and inf["cost"] == info["cost"][i] and inf["low_supply"] == info["low_supply"][i]


@pytest.mark.parametrize("kwargs, match", [
    ({"false_alarm_cost": -1.0}, "false_alarm_cost = -1.0: must be a finite number >= 0"),
    ({"miss_cost": float("nan")}, "miss_cost = nan: must be a finite number >= 0"),
    ({"detection_reward": "1"}, "detection_reward '1': give a number >= 0"),
    ({"false_alarm_cost": True}, "false_alarm_cost True: give a number >= 0"),
])
def test_bad_prices_are_refused_naming_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id("detect"), **kwargs)
    with pytest.raises(ValueError, match=match):
        gym.make_vec(env_id("detect"), num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
