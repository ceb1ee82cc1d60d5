"""Datasets: contents, determinism across worker counts, atomic writes, resume, torch."""

import json

import h5py
import numpy as np
import pytest

import pump_env.datasets as ds
from pump_env.versions import MODEL_VERSION


def _read(path):
    with h5py.File(path, "r") as f:
        g = f["quick"]
        return {k: g[k][:] for k in ("obs", "fault_class", "severity", "t", "episode", "scenarios")}


def _same(a, b):
    return all(np.array_equal(a[k], b[k]) for k in a)


@pytest.mark.slow
def test_dataset_contents_and_worker_independence(tmp_path):
    one = ds.write_dataset("detect-v2", "quick", tmp_path / "a.h5", workers=1, limit=4, progress=False)
    two = ds.write_dataset("detect-v2", "quick", tmp_path / "b.h5", workers=2, limit=4, progress=False)
    a, b = _read(one), _read(two)
    assert _same(a, b)
    assert a["obs"].shape[1:] == (100, 5) and a["obs"].dtype == np.float32
    assert a["obs"].shape[0] == a["fault_class"].shape[0] == 4 * 100  # 10 s in 0.1 s windows
    assert list(np.unique(a["episode"])) == [0, 1, 2, 3]
    scenario = json.loads(a["scenarios"][2])
    assert scenario["sensors"]["channels"] == ["p_out", "p_case", "q_case", "speed", "oil_temperature"]
    with h5py.File(one, "r") as f:
        assert f["quick"].attrs["suite"] == "detect-v2" and len(f["quick"].attrs["suite_hash"]) == 12
        assert f["quick"].attrs["model_version"] == MODEL_VERSION


def interrupt_at_third_episode(target, limit: int, monkeypatch) -> None:
    """Write the quick split's first ``limit`` episodes to ``target``, interrupted (Ctrl-C)
    while the third is simulated: two complete episodes stay in ``target.partial``."""
    real = ds.episode_windows
    calls = {"n": 0}

    def dies_on_third(*args):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(ds, "episode_windows", dies_on_third)
    with pytest.raises(KeyboardInterrupt):
        ds.write_dataset("detect-v2", "quick", target, limit=limit, progress=False)
    monkeypatch.setattr(ds, "episode_windows", real)


def test_interrupted_writer_leaves_no_file_and_resumes_to_the_same_contents(tmp_path, monkeypatch):
    reference = _read(ds.write_dataset("detect-v2", "quick", tmp_path / "ref.h5", limit=3, progress=False))
    target = tmp_path / "out.h5"
    interrupt_at_third_episode(target, 3, monkeypatch)
    assert not target.exists() and (tmp_path / "out.h5.partial").exists()
    ds.write_dataset("detect-v2", "quick", target, limit=3, progress=False)
    assert _same(_read(target), reference)
    assert not (tmp_path / "out.h5.partial").exists()


def test_torch_reader(tmp_path):
    import torch

    path = ds.write_dataset("diagnose-v2", "quick", tmp_path / "d.h5", limit=2, progress=False)
    data = ds.WindowDataset(path, "quick")
    x, y = data[5]
    assert x.shape == (100, 5) and x.dtype == torch.float32 and y.dtype == torch.int64
    loader = torch.utils.data.DataLoader(data, batch_size=32)
    xb, yb = next(iter(loader))
    assert xb.shape == (32, 100, 5) and len(data) == 200


def test_bad_requests_are_refused(tmp_path):
    with pytest.raises(ValueError, match="monitoring suites"):
        ds.write_dataset("maintain-v2", "quick", tmp_path / "m.h5", progress=False)
    with pytest.raises(ValueError, match="does not exist"):
        ds.write_dataset("detect-v2", "quick", tmp_path / "no" / "x.h5", progress=False)


def test_dataset_cli(tmp_path, capsys):
    from pump_env.cli import main

    assert main(["dataset", "detect-v2", "--split", "quick", "--out", str(tmp_path / "c.h5"),
                 "--limit", "1"]) == 0
    assert (tmp_path / "c.h5").exists() and "wrote" in capsys.readouterr().out


def test_load_arrays_gives_a_split_in_one_call(tmp_path, monkeypatch):
    path = tmp_path / "q.h5"
    x, y, groups, meta = ds.load_arrays("diagnose-v2", "quick", path=path, limit=2, progress=False)
    assert x.shape == (200, 100, 5) and x.dtype == np.float32 and y.shape == groups.shape == (200,)
    assert set(groups) == {0, 1} and meta["episodes"] == 2 and meta["model_version"] == MODEL_VERSION
    assert meta["channels"] == ["p_out", "p_case", "q_case", "speed", "oil_temperature"]
    assert meta["units"][0] == "Pa"
    assert meta["class_names"][0] == "healthy" and meta["sample_rate"] == 1000.0
    with h5py.File(path, "r") as f:
        assert json.loads(f["quick"].attrs["class_names"])[1] == "jamming"

    def no_writing(*args, **kwargs):
        raise AssertionError("the file exists: nothing to write")

    monkeypatch.setattr(ds, "write_dataset", no_writing)
    again = ds.load_arrays("diagnose-v2", "quick", path=path, limit=2)
    assert np.array_equal(again[0], x) and np.array_equal(again[1], y)
    with pytest.raises(ValueError, match="not detect-v2"):
        ds.load_arrays("detect-v2", "quick", path=path)
