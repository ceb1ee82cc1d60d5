"""The Gymnasium environments: API checks, determinism, vector agreement, autoreset,
observation bounds, label keys, the SB3 adapter."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import pump_env  # noqa: F401  (registers the ids)
from pump_env.sampler import SamplerConfig

IDS = ["PumpHealth/Detect-v3", "PumpHealth/Diagnose-v3", "PumpHealth/Maintain-v2"]
SHORT = {"duration": 3.0}  # short episodes keep the suite fast
LABEL_KEYS = {"fault_class", "fault_active", "severity", "onset_time", "t", "cost", "solver_ok", "clipped"}


def _kwargs(env_id):
    if env_id.endswith("Maintain-v2"):  # fast wear so that failures happen within a few flights
        return {"config": {"max_flights": 12, "wear_rates": {"slipper-wear": 0.05, "piston-wear": 0.03}}}
    return {"sampler": SamplerConfig(**SHORT)}


def _env(env_id, **kw):
    return gym.make(env_id, **_kwargs(env_id), **kw).unwrapped


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_and_sb3_checkers(env_id):
    check_env(_env(env_id), skip_render_check=True)
    from stable_baselines3.common.env_checker import check_env as sb3_check

    sb3_check(_env(env_id), warn=True)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.slow
def test_seeded_rollout_is_reproducible_and_labels_are_stable(env_id):
    def rollout():
        env = _env(env_id)
        rng = np.random.default_rng(0)
        obs, info = env.reset(seed=42)
        trace, dtypes = [obs], None
        for _ in range(1000):
            a = int(rng.integers(0, env.action_space.n)) if rng.random() < 0.05 else 0
            obs, r, term, trunc, info = env.step(a)
            assert isinstance(r, float) and isinstance(term, bool) and isinstance(trunc, bool)
            assert set(info) == LABEL_KEYS
            kinds = {k: (type(v), getattr(v, "dtype", None)) for k, v in info.items()}
            assert dtypes is None or kinds == dtypes
            dtypes = kinds
            assert env.observation_space.contains(obs)
            trace.append(obs)
            if term or trunc:
                obs, info = env.reset()
                assert "scenario" in info
                trace.append(obs)
        return np.stack(trace)

    assert np.array_equal(rollout(), rollout())


def test_replay_a_scenario_exactly():
    env = _env("PumpHealth/Detect-v3")
    _, info = env.reset(seed=5)
    first = [env.step(0)[0] for _ in range(10)]
    env.reset(seed=99)
    _, info2 = env.reset(options={"scenario": info["scenario"]})
    assert info2["scenario"] == info["scenario"]
    assert all(np.array_equal(a, env.step(0)[0]) for a in first)


@pytest.mark.parametrize("env_id", IDS)
def test_pickle_round_trip(env_id):
    env = _env(env_id)
    clone = pickle.loads(pickle.dumps(env))
    a, _ = env.reset(seed=1)
    b, _ = clone.reset(seed=1)
    assert np.array_equal(a, b)
    assert np.array_equal(env.step(0)[0], clone.step(0)[0])


@pytest.mark.parametrize("env_id", IDS)
def test_native_vector_env_equals_scalar_envs_bit_for_bit(env_id):
    n, steps = 3, 40
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **_kwargs(env_id))
    obs_v, _ = venv.reset(seed=10)
    scalars = [_env(env_id) for _ in range(n)]
    obs_s = [e.reset(seed=10 + i)[0] for i, e in enumerate(scalars)]
    assert all(np.array_equal(obs_v[i], obs_s[i]) for i in range(n))
    for k in range(steps):  # NEXT_STEP autoreset mirrors a scalar loop that resets after done
        obs_v, r_v, te_v, tr_v, _ = venv.step(np.full(n, k % 2, dtype=int))
        for i, e in enumerate(scalars):
            if getattr(e, "_pending_reset", False):
                o, _ = e.reset()
                e._pending_reset = False
                assert np.array_equal(obs_v[i], o) and r_v[i] == 0.0
                continue
            o, r, te, tr, _ = e.step(k % 2)
            assert np.array_equal(obs_v[i], o) and r_v[i] == r and te_v[i] == te and tr_v[i] == tr
            e._pending_reset = te or tr


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.slow
def test_sync_async_and_native_agree(env_id):
    kw = _kwargs(env_id)
    runs = []
    for mode, extra in (("sync", {}), ("async", {"vector_kwargs": {"context": "spawn"}}),
                        ("vector_entry_point", {})):
        venv = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode, **kw, **extra)
        obs, _ = venv.reset(seed=3)
        trace = [obs]
        for _ in range(35 if not env_id.endswith("Maintain-v2") else 8):
            trace.append(venv.step(np.zeros(2, dtype=int))[0])
        venv.close()
        runs.append(np.stack(trace))
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[0], runs[2])


@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_every_autoreset_mode(mode):
    from pump_env.vector import DiagnoseVectorEnv

    venv = DiagnoseVectorEnv(num_envs=2, sampler=SamplerConfig(duration=1.0), autoreset_mode=mode)
    assert venv.metadata["autoreset_mode"] == mode
    venv.reset(seed=0)
    actions = np.array([1, 0])  # sub-env 0 declares at once and ends
    obs, r, te, tr, info = venv.step(actions)
    assert te[0] and not te[1]
    if mode == AutoresetMode.SAME_STEP:
        assert info["_final_obs"][0] and info["final_obs"][0].shape == obs[0].shape
        assert venv._ep.batch.step_index[0] == 1  # already restarted
    elif mode == AutoresetMode.NEXT_STEP:
        obs2, r2, te2, *_ = venv.step(np.array([1, 0]))
        assert r2[0] == 0.0 and not te2[0]  # the reset step ignores the action
    else:
        with pytest.raises(RuntimeError, match="autoreset is disabled"):
            venv.step(actions)
        venv.reset(options={"reset_mask": np.array([True, False])})
        venv.step(np.array([0, 0]))


def test_observations_stay_inside_the_space_over_whole_episodes():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    @settings(max_examples=6, deadline=None)
    @given(seed=st.integers(0, 10**6), p_healthy=st.floats(0.0, 1.0),
           family=st.sampled_from(["basic", "paper", "flight"]))
    def check(seed, p_healthy, family):
        env = gym.make("PumpHealth/Detect-v3", sampler=SamplerConfig(
            duration=2.0, p_healthy=p_healthy, families=(family,))).unwrapped
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            assert env.observation_space.contains(obs) and np.all(np.isfinite(obs))
            obs, _, te, tr, info = env.step(0)
            done = te or tr
            assert info["solver_ok"]

    check()


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.slow
def test_sb3_ppo_runs_through_the_adapter(env_id):
    from stable_baselines3 import PPO

    from pump_env.sb3 import PumpVecEnv

    venv = PumpVecEnv(env_id, num_envs=4, seed=0, **_kwargs(env_id))
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=2048)
    obs = venv.reset()
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (4,)


def test_diagnose_judges_a_declaration_by_the_faults_present_when_it_is_made():
    """Naming a fault before its onset is wrong, after it right; each step with the fault
    present and undeclared costs 0.002; monitoring a healthy episode to the end earns +1."""
    from faults import CLASS_NAMES
    from pump_env.envs.tasks import DELAY_COST

    env = _env("PumpHealth/Diagnose-v3")
    assert env.action_space.n == len(CLASS_NAMES) == 6
    leak = CLASS_NAMES.index("internal-leakage")
    late_wear = {"base": "rated", "name": "late-wear", "duration": 1.0,
                 "faults": [{"kind": "piston-wear", "onset": 0.55, "severity": 0.5}]}
    env.reset(options={"scenario": late_wear})
    _, reward, terminated, _, info = env.step(leak)  # at 0.1 s: no fault yet
    assert terminated and info["fault_class"] == 0 and reward == -1.0
    env.reset(options={"scenario": late_wear})
    rewards = [env.step(0)[1] for _ in range(6)]  # decisions at 0.1 .. 0.6 s
    assert rewards[:4] == [0.0] * 4 and rewards[-1] == pytest.approx(-DELAY_COST)
    _, reward, terminated, *_ = env.step(leak)
    assert terminated and reward == 1.0
    env.reset(options={"scenario": {"base": "rated", "name": "quiet", "duration": 1.0}})
    rewards, truncated = [], False
    while not truncated:
        _, reward, terminated, truncated, _ = env.step(0)
        rewards.append(reward)
        assert not terminated
    assert len(rewards) == 9 and rewards[-1] == 1.0 and all(r == 0.0 for r in rewards[:-1])


def test_detect_scores_each_fault_event_and_keeps_monitoring():
    """Two jams: the first alarmed 0.3 s in (hit), the second never (a miss when its
    window closes); an alarm raised in between, with no jam in progress, is false."""
    from pump_env.envs.tasks import GRACE, detection_reward

    env = _env("PumpHealth/Detect-v3")
    jams = {"base": "rated", "name": "two-jams", "duration": 6.0, "faults": [
        {"kind": "jamming", "episodes": [{"start": 0.5, "duration": 0.3, "severity": 0.5},
                                         {"start": 3.0, "duration": 0.3, "severity": 0.5}]}]}
    env.reset(options={"scenario": jams})
    plan = {8: 1, 9: 0, 25: 1, 26: 0}  # decision k at t = 0.1 (k + 1)
    rewards = {}
    for k in range(59):
        _, reward, terminated, truncated, _ = env.step(plan.get(k, 0))
        assert not terminated
        if reward:
            rewards[round(0.1 * (k + 1), 1)] = reward
    hit = float(detection_reward(0.9 - 0.5))
    closed = round(3.0 + 0.3 + GRACE - 0.1, 1)  # paid by the step that reaches the window's end
    assert rewards == {0.9: pytest.approx(hit), 2.6: -1.0, closed: -1.0} and truncated


def test_render_returns_an_image():
    env = gym.make("PumpHealth/Detect-v3", sampler=SamplerConfig(**SHORT), render_mode="rgb_array")
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_bad_arguments_are_rejected_clearly():
    with pytest.raises(ValueError, match="obs_mode 'raw'"):
        gym.make("PumpHealth/Detect-v3", obs_mode="raw")
    with pytest.raises(ValueError, match="unknown sensor channel"):
        gym.make("PumpHealth/Detect-v3", channels=("p_out", "thermo"))
    env = _env("PumpHealth/Detect-v3")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(5)


def test_solver_failure_ends_the_episode_with_a_finite_observation():
    env = _env("PumpHealth/Detect-v3")
    env.reset(seed=0)
    env._episodes.batch.max_steps = 3  # starve the integrator
    obs, reward, terminated, truncated, info = env.step(0)
    assert terminated and not truncated and info["solver_ok"] is False
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
    assert reward == 0.0


def test_sensor_sample_rate_decimates_through_block_means():
    fast = _env("PumpHealth/Detect-v3")
    slow = _env("PumpHealth/Detect-v3", sample_rate=200.0)
    a, _ = fast.reset(seed=4)
    b, _ = slow.reset(seed=4)
    assert a.shape == (100, 5) and b.shape == (20, 5)
    assert np.allclose(b, a.reshape(20, 5, 5).mean(axis=1), atol=1e-6)
    with pytest.raises(ValueError, match="sample_rate 300"):
        _env("PumpHealth/Detect-v3", sample_rate=300.0)


def test_the_scenario_record_names_its_sensors_and_a_mismatch_is_refused():
    env = _env("PumpHealth/Detect-v3")
    _, info = env.reset(seed=2)
    assert info["scenario"]["sensors"] == {"channels": ["p_out", "p_case", "q_case", "speed", "oil_temperature"],
                                           "sample_rate": 1000.0}
    other = _env("PumpHealth/Detect-v3", channels=("p_out", "swash_angle"))
    with pytest.raises(ValueError, match="was recorded with sensors"):
        other.reset(options={"scenario": info["scenario"]})


def test_the_default_env_reads_what_the_suites_read_and_v2_keeps_its_four_channels():
    """Benchmark v3 item 8: ``gym.make`` of Detect-v3 / Diagnose-v3 observes the five
    channels every monitoring suite reads; the v2 ids, still registered for results
    recorded on them, read the four they did, with bit-identical readings there."""
    from pump_env.benchmark.suites import SUITES
    from pump_env.envs import LEGACY, env_id, task_of
    from pump_env.sensors import DEFAULT_CHANNELS, MONITOR_CHANNELS

    for task in ("detect", "diagnose"):
        current = gym.make(env_id(task), sampler=SamplerConfig(**SHORT)).unwrapped
        assert current._episodes.sensors.names == MONITOR_CHANNELS
        assert all(s.channels == MONITOR_CHANNELS for name, suite in SUITES.items()
                   if name.startswith(task) for s in suite.splits.values())
        with pytest.warns(DeprecationWarning, match="out of date"):
            old = gym.make(f"PumpHealth/{task.capitalize()}-v2", sampler=SamplerConfig(**SHORT)).unwrapped
        assert old._episodes.sensors.names == DEFAULT_CHANNELS and LEGACY[old.spec.id] == task_of(old.spec.id) == task
        a, _ = current.reset(seed=11)
        b, _ = old.reset(seed=11)
        assert a.shape == (100, 5) and b.shape == (100, 4) and np.array_equal(a[:, :4], b)
    with pytest.raises(ValueError, match="Detect-v3"):
        task_of("PumpHealth/Detect-v1")
