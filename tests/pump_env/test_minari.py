"""Minari export: loadable, complete, labelled, and every episode replays bit for bit."""

import json

import gymnasium as gym
import minari
import numpy as np
import pytest

import pump_env  # noqa: F401
from pump_env.benchmark.runner import evaluate
from pump_env.cli import main
from pump_env.minari_export import dataset_id, record_minari


@pytest.fixture(scope="module")
def detect_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("minari")
    record_minari("detect-v2", "quick", root, agent_name="threshold", limit=4, num_envs=3, progress=False)
    return root


def _load(root, ident, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    return minari.load_dataset(ident)


def test_export_loads_with_every_step_and_label(detect_root, monkeypatch):
    ds = _load(detect_root, "pump-env/detect-v2-quick-threshold-v0", monkeypatch)
    assert ds.total_episodes == 4
    assert ds.observation_space == gym.spaces.Box(-20.0, 20.0, (100, 5), np.float32)
    runner = evaluate("threshold", "detect-v2", "quick", num_envs=4, progress=False)["records"]
    for k, ep in enumerate(ds.iterate_episodes()):
        steps = len(ep.actions)
        assert steps == runner[k]["steps"]
        assert ep.observations.shape == (steps + 1, 100, 5)
        assert ep.rewards.sum() == pytest.approx(runner[k]["return"])
        assert ep.terminations[-1] or ep.truncations[-1]
        assert not (ep.terminations[:-1].any() or ep.truncations[:-1].any())
        assert ep.infos["fault_class"].shape == (steps + 1,)
        assert ep.infos["severity"].shape[0] == steps + 1
        assert np.all(np.diff(ep.infos["t"]) > 0)


def test_every_episode_replays_from_its_metadata(detect_root, monkeypatch):
    ds = _load(detect_root, "pump-env/detect-v2-quick-threshold-v0", monkeypatch)
    env = ds.recover_environment()
    metas = list(ds.storage.get_episode_metadata(range(ds.total_episodes)))
    for meta, ep in zip(metas, ds.iterate_episodes()):
        scenario = json.loads(meta["options"]["scenario"])
        obs, _ = env.reset(options={"scenario": scenario})
        assert np.array_equal(obs, ep.observations[0])
        for k, action in enumerate(ep.actions):
            obs, reward, *_ = env.step(int(action))
            assert np.array_equal(obs, ep.observations[k + 1]) and reward == ep.rewards[k]
        seeded, _ = env.reset(seed=int(meta["seed"]))
        assert np.array_equal(seeded, ep.observations[0])


def test_cli_minari_maintain_and_refusals(tmp_path, monkeypatch, capsys):
    assert main(["dataset", "maintain-v2", "--format", "minari", "--out", str(tmp_path), "--limit", "2"]) == 0
    ident = dataset_id("maintain-v2", "quick", "run-to-failure")
    assert ident in capsys.readouterr().out
    ds = _load(tmp_path, ident, monkeypatch)
    assert ds.total_episodes == 2 and set(np.concatenate([e.actions for e in ds.iterate_episodes()])) == {0}
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with pytest.raises(SystemExit, match="already exists"):
        main(["dataset", "maintain-v2", "--format", "minari", "--out", str(tmp_path), "--limit", "2"])
    with pytest.raises(SystemExit, match="limit must be in 1 .. 8"):
        main(["dataset", "maintain-v2", "--format", "minari", "--out", str(tmp_path), "--limit", "9"])
    with pytest.raises(SystemExit, match="--workers and --backend apply to --format hdf5"):
        main(["dataset", "detect-v2", "--format", "minari", "--out", str(tmp_path), "--workers", "2"])
    with pytest.raises(SystemExit, match="does not exist"):
        main(["dataset", "maintain-v2", "--format", "minari", "--out", str(tmp_path / "no" / "such")])
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing written or removed
