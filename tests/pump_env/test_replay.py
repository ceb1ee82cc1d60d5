"""Replay mode: an env reading a recorded split gives what the live env gives, bit for bit."""

import gymnasium as gym
import h5py
import numpy as np
import pytest

import pump_env  # noqa: F401
from pump_env.benchmark.suites import suite
from pump_env.datasets import write_dataset

SPLIT = suite("detect-v2").split("quick")
SEEDS = list(SPLIT.seeds)[:5]


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    return write_dataset("detect-v2", "quick", tmp_path_factory.mktemp("replay") / "quick.h5",
                         limit=len(SEEDS), progress=False)


def _same_info(a: dict, b: dict):
    assert set(a) == set(b)
    for k in a:
        if k != "scenario":
            assert np.array_equal(np.asarray(a[k]), np.asarray(b[k])), k


@pytest.mark.parametrize("env_id", ["PumpHealth/Detect-v3", "PumpHealth/Diagnose-v3"])
def test_scalar_replay_equals_the_live_env(recording, env_id):
    live = gym.make(env_id, **SPLIT.env_kwargs())
    replay = gym.make(env_id, episodes=str(recording))
    rng = np.random.default_rng(1)
    steps = 0
    for seed in SEEDS:
        (o1, i1), (o2, i2) = live.reset(seed=seed), replay.reset(seed=seed)
        assert np.array_equal(o1, o2) and o1.dtype == o2.dtype and i1["scenario"] == i2["scenario"]
        _same_info(i1, i2)
        done = False
        while not done:
            action = int(rng.integers(live.action_space.n)) if rng.random() < 0.03 else 0
            a, b = live.step(action), replay.step(action)
            assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]
            _same_info(a[4], b[4])
            done = a[2] or a[3]
            steps += 1
    assert steps > 50


def test_vector_replay_equals_the_live_vector_env(recording):
    kwargs = dict(num_envs=len(SEEDS), vectorization_mode="vector_entry_point")
    live = gym.make_vec("PumpHealth/Detect-v3", **kwargs, **SPLIT.env_kwargs())
    replay = gym.make_vec("PumpHealth/Detect-v3", **kwargs, episodes=str(recording))
    (o1, _), (o2, _) = live.reset(seed=SEEDS), replay.reset(seed=SEEDS)
    assert np.array_equal(o1, o2)
    done = np.zeros(len(SEEDS), dtype=bool)
    rng = np.random.default_rng(2)
    while not done.all():  # as the benchmark runner drives a split: finished sub-envs ignored
        actions = np.where(done | (rng.random(len(SEEDS)) > 0.02), 0, 1)
        a, b = live.step(actions), replay.step(actions)
        live_members = ~done
        for x, y in zip(a[:4], b[:4]):
            assert np.array_equal(x[live_members], y[live_members])
        for k in a[4]:
            if not k.startswith("_") and k != "scenario":
                assert np.array_equal(np.asarray(a[4][k])[live_members], np.asarray(b[4][k])[live_members]), k
        done |= a[2] | a[3]
    # past the recording: every sub-env is exhausted (zero windows, no reward, ended at once)
    after = [replay.step(np.zeros(len(SEEDS), dtype=np.int64)) for _ in range(2)]
    assert all(not b[0].any() and not b[1].any() for b in after)
    ended = after[0][2] | after[1][2]
    assert ended.all() and not any(b[4]["solver_ok"][b[2]].any() for b in after)


def test_replay_refuses_what_it_cannot_serve(recording, tmp_path):
    replay = gym.make("PumpHealth/Detect-v3", episodes=str(recording))
    with pytest.raises(ValueError, match="not recorded in"):
        replay.reset(seed=SEEDS[-1] + 1)  # a seed of the split beyond the recorded ones
    with pytest.raises(ValueError, match="do not pass sampler"):
        gym.make("PumpHealth/Detect-v3", episodes=str(recording), sampler={"duration": 5.0})
    with pytest.raises(ValueError, match="no dataset file"):
        gym.make("PumpHealth/Detect-v3", episodes=str(tmp_path / "nope.h5"))
    with pytest.raises(ValueError, match="no split 'train'"):
        gym.make("PumpHealth/Detect-v3", episodes=f"{recording}::train")
    old = tmp_path / "old.h5"
    with h5py.File(recording, "r") as src, h5py.File(old, "w") as dst:
        src.copy("quick", dst)
        dst["quick"].attrs["format"] = 1
    with pytest.raises(ValueError, match="format 1"):
        gym.make("PumpHealth/Detect-v3", episodes=str(old))


def test_a_recording_of_another_format_or_model_version_says_which():
    """A recorded split stands for today's model only at today's format and model version;
    the message names what differs (a file of the format before versions has no model
    version, and once read "model version None")."""
    from pump_env.envs.replay import FORMAT, stale_recording
    from pump_env.versions import MODEL_VERSION

    assert stale_recording({"format": FORMAT, "model_version": MODEL_VERSION}, "d.h5") is None
    assert f"d.h5 is dataset format 3; today's is {FORMAT}" in stale_recording({"format": 3, "model_hash": "b0c5b29fd064"}, "d.h5")
    assert f"model version 1.0, not today's {MODEL_VERSION}" in stale_recording(
        {"format": FORMAT, "model_version": "1.0"}, "d.h5")


def test_a_recording_rebuilds_the_sampler_class_that_drew_it(recording, tmp_path):
    """The file records the sampler's class; a subclass (re-timed missions) replays as
    itself, not as a plain SamplerConfig, and no other class can be named."""
    import dataclasses
    import shutil

    from agents.augment import RetimedEdges
    from pump_env.envs.replay import Recording
    from pump_env.sampler import SamplerConfig

    with h5py.File(recording, "r") as f:
        assert f["quick"].attrs["sampler_class"] == "pump_env.sampler.SamplerConfig"
    assert type(Recording.open(str(recording)).sampler) is SamplerConfig
    retimed = RetimedEdges(**dataclasses.asdict(SPLIT.config), rise_range=(0.05, 0.5))
    fields = {k: list(v) if isinstance(v, tuple) else v for k, v in retimed.asdict().items()}
    rebuilt = SamplerConfig.from_record(RetimedEdges.class_name(), fields)
    assert type(rebuilt) is RetimedEdges and rebuilt == retimed and rebuilt.sample(3) == retimed.sample(3)
    copy = tmp_path / "named.h5"
    for name in ("os.system", "pump_env.sampler.dataclass"):
        shutil.copy(recording, copy)
        with h5py.File(copy, "a") as f:
            f["quick"].attrs["sampler_class"] = name
        with pytest.raises(ValueError, match=f"sampler class '{name}' is not a known sampler"):
            Recording.open(str(copy))
    shutil.copy(recording, copy)
    with h5py.File(copy, "a") as f:  # written before the class was recorded: a plain sampler
        del f["quick"].attrs["sampler_class"]
    assert type(Recording.open(str(copy)).sampler) is SamplerConfig
