"""Scale-out on Ray: datasets and evaluation give what a local run gives, a dataset resumes
on Ray where a local run stopped, the CLI flags, and RLlib PPO on Detect with two env runners."""

import json

import h5py
import numpy as np
import pytest

import pump_env.datasets as ds
from pump_env.benchmark.runner import evaluate
from pump_env.cli import main
from tests.helpers import load_script

from .test_datasets import _read, _same, interrupt_at_third_episode

pytestmark = pytest.mark.slow

ray = pytest.importorskip("ray", reason="Ray is not installed: pip install 'pump-env[distributed]'")


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    from pump_env.distributed import connect

    connect(num_cpus=2)
    yield
    ray.shutdown()


def test_a_dataset_written_on_ray_is_the_local_one_and_resumes_a_local_run(tmp_path, monkeypatch):
    local = _read(ds.write_dataset("detect-v2", "quick", tmp_path / "a.h5", limit=5, progress=False))
    on_ray = ds.write_dataset("detect-v2", "quick", tmp_path / "b.h5", limit=5, progress=False, backend="ray",
                              batch=2)
    assert _same(_read(on_ray), local)
    with h5py.File(tmp_path / "a.h5") as a, h5py.File(on_ray) as b:
        assert dict(a["quick"].attrs) == dict(b["quick"].attrs)

    target = tmp_path / "c.h5"
    interrupt_at_third_episode(target, 5, monkeypatch)
    with h5py.File(tmp_path / "c.h5.partial") as f:
        assert f["quick"].attrs["episodes_done"] == 2
    ds.write_dataset("detect-v2", "quick", target, limit=5, progress=False, backend="ray", batch=2)
    assert _same(_read(target), local) and not (tmp_path / "c.h5.partial").exists()


@pytest.mark.parametrize("agent, suite", [("threshold", "detect-v2"), ("declare-at-end", "diagnose-v2")])
def test_an_evaluation_on_ray_has_the_local_records(agent, suite):
    local = evaluate(agent, suite, "quick", num_envs=3, progress=False)
    on_ray = evaluate(agent, suite, "quick", num_envs=3, progress=False, backend="ray")
    assert json.dumps(on_ray, sort_keys=True) == json.dumps(local, sort_keys=True)  # NaN metrics too
    assert on_ray["episodes"] == 16


def test_the_cli_runs_on_ray_and_checks_its_flags(tmp_path, capsys):
    assert main(["dataset", "detect-v2", "--limit", "2", "--backend", "ray", "--out", str(tmp_path / "d.h5")]) == 0
    assert _read(tmp_path / "d.h5")["obs"].shape == (200, 100, 5)
    assert main(["evaluate", "never", "--suite", "detect-v2", "--backend", "ray"]) == 0
    assert "never on detect-v2/quick" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="--address joins a Ray cluster: give it with --backend ray"):
        main(["evaluate", "never", "--suite", "detect-v2", "--address", "auto"])
    with pytest.raises(ValueError, match="backend 'spark': allowed local, ray"):
        ds.write_dataset("detect-v2", "quick", tmp_path / "e.h5", backend="spark")
    with pytest.raises(ValueError, match="batch = 0: allowed 1 .. 1024"):
        ds.write_dataset("detect-v2", "quick", tmp_path / "e.h5", backend="ray", batch=0)


def test_rllib_trains_ppo_on_detect_with_two_env_runners():
    pytest.importorskip("ray.rllib", reason="RLlib is not installed: pip install 'pump-env[distributed]'")
    returns = load_script("examples/rllib_ppo_detect.py").main(["--iterations", "1", "--split", "quick", "--batch", "200"])
    assert len(returns) == 1 and np.isfinite(returns[0])  # quick episodes are 100 steps: some end
