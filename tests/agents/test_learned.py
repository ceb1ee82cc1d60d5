"""The learned baselines: CNN (train, checkpoint, score on Diagnose) and PPO (train, save, score)."""

import torch

from pump_env.benchmark.runner import evaluate
from pump_env.cli import main


def test_train_checkpoint_and_evaluate(tmp_path, capsys):
    ckpt = tmp_path / "cnn.pt"
    assert main(["train", "cnn", "--suite", "diagnose-v1", "--split", "quick", "--limit", "4",
                 "--epochs", "3", "--out", str(ckpt)]) == 0
    data = torch.load(ckpt, weights_only=True)
    assert data["config"] == {"channels": 4, "window": 100, "n_classes": 7, "width": 32}
    assert data["suite"] == "diagnose-v1" and len(data["suite_hash"]) == 12
    assert data["class_names"][0] == "healthy"
    result = evaluate(f"cnn={ckpt}", "diagnose-v1", "quick", progress=False)
    assert result["episodes"] == 16 and 0.0 <= result["metrics"]["accuracy"] <= 1.0
    assert "pump-env evaluate cnn=" in capsys.readouterr().out


def test_training_is_seeded(tmp_path):
    from agents.classifiers import train_cnn
    from pump_env.datasets import WindowDataset, write_dataset

    path = write_dataset("diagnose-v1", "quick", tmp_path / "d.h5", limit=2, progress=False)
    data = WindowDataset(path, "quick")
    a = train_cnn(data, epochs=1, seed=3, progress=False)["state_dict"]
    b = train_cnn(data, epochs=1, seed=3, progress=False)["state_dict"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_ppo_trains_saves_and_scores(tmp_path, capsys):
    model = tmp_path / "ppo.zip"
    assert main(["train", "ppo", "--suite", "detect-v1", "--split", "quick", "--timesteps", "512",
                 "--out", str(model)]) == 0
    assert model.exists() and "pump-env evaluate ppo=" in capsys.readouterr().out
    result = evaluate(f"ppo={model}", "detect-v1", "quick", progress=False)
    assert result["episodes"] == 16 and 0.0 <= result["metrics"]["detection_rate"] <= 1.0
