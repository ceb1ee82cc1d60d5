"""The learned baselines: CNN (train, checkpoint, score on Diagnose) and PPO (train, save, score)."""

import zipfile

import pytest
import torch

from pump_env.benchmark.runner import evaluate
from pump_env.cli import main

pytestmark = pytest.mark.slow


def test_train_checkpoint_and_evaluate(tmp_path, capsys):
    ckpt = tmp_path / "cnn.pt"
    assert main(["train", "cnn", "--suite", "diagnose-v2", "--split", "quick", "--limit", "4",
                 "--epochs", "3", "--out", str(ckpt)]) == 0
    data = torch.load(ckpt, weights_only=True)
    assert data["config"] == {"channels": 5, "window": 100, "n_classes": 6, "width": 32}
    assert data["suite"] == "diagnose-v2" and len(data["suite_hash"]) == 12
    assert data["class_names"][0] == "healthy"
    result = evaluate(f"cnn={ckpt}", "diagnose-v2", "quick", progress=False)
    assert result["episodes"] == 16 and 0.0 <= result["metrics"]["balanced_accuracy"] <= 1.0
    assert "pump-env evaluate cnn=" in capsys.readouterr().out


def test_training_is_seeded(tmp_path):
    from agents.classifiers import train_cnn
    from pump_env.datasets import WindowDataset, write_dataset

    path = write_dataset("diagnose-v2", "quick", tmp_path / "d.h5", limit=2, progress=False)
    data = WindowDataset(path, "quick")
    a = train_cnn(data, epochs=1, seed=3, progress=False)["state_dict"]
    b = train_cnn(data, epochs=1, seed=3, progress=False)["state_dict"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_ppo_trains_saves_and_scores(tmp_path, capsys):
    model = tmp_path / "ppo.zip"
    assert main(["train", "ppo", "--suite", "detect-v2", "--split", "quick", "--timesteps", "512",
                 "--out", str(model)]) == 0
    assert model.exists() and "pump-env evaluate ppo=" in capsys.readouterr().out
    result = evaluate(f"ppo={model}", "detect-v2", "quick", progress=False)
    assert result["episodes"] == 16 and 0.0 <= result["metrics"]["event_detection_rate"] <= 1.0


class _Payload:
    """Unpickling this opens (creates) a marker file: the proof that code ran."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _rewrite_zip(src, dst, replace: dict):
    import zipfile

    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for name in a.namelist():
            b.writestr(name, replace.get(name, a.read(name)))


def test_ppo_models_load_without_running_code_from_the_file(tmp_path):
    import base64
    import io
    import json
    import pickle
    import zipfile

    import numpy as np
    import pytest
    from stable_baselines3 import PPO

    from agents.rl import PpoAgent, train_ppo
    from pump_env.benchmark.suites import suite

    split = suite("detect-v2").split("quick")
    model = tmp_path / "ppo.zip"
    train_ppo("PumpHealth/Detect-v3", split.env_kwargs(), 256, num_envs=2, out=model, progress=False)
    agent = PpoAgent("PumpHealth/Detect-v3", str(model))
    obs = np.random.default_rng(0).normal(size=(5, 100, 5)).astype(np.float32)
    expected, _ = PPO.load(model, device="cpu").predict(obs, deterministic=True)
    assert np.array_equal(agent.act(obs, {}), expected)  # the same policy, rebuilt from weights

    marker = tmp_path / "ran"
    payload = {":serialized:": base64.b64encode(pickle.dumps(_Payload(marker))).decode()}
    with zipfile.ZipFile(model) as archive:
        data = json.loads(archive.read("data"))
    data.update(lr_schedule=payload, observation_space=payload, policy_class=payload)
    evil = tmp_path / "evil.zip"
    _rewrite_zip(model, evil, {"data": json.dumps(data)})
    PpoAgent("PumpHealth/Detect-v3", str(evil))
    assert not marker.exists()

    buf = io.BytesIO()
    pickle.dump({"weights": _Payload(marker)}, buf)
    _rewrite_zip(model, tmp_path / "evil2.zip", {"policy.pth": buf.getvalue()})
    with pytest.raises(ValueError, match="more than tensors"):
        PpoAgent("PumpHealth/Detect-v3", str(tmp_path / "evil2.zip"))
    assert not marker.exists()
    with pytest.raises(ValueError, match="does not fit the MlpPolicy of PumpHealth/Diagnose-v3"):
        PpoAgent("PumpHealth/Diagnose-v3", str(model))
    with pytest.raises(ValueError, match="no such file"):
        PpoAgent("PumpHealth/Detect-v3", str(tmp_path / "none.zip"))


def test_features_baseline_trains_scores_and_refuses_untrusted_files(tmp_path, capsys):
    import numpy as np
    import pytest
    import skops.io as sio

    from agents.features import load_model

    model = tmp_path / "f.skops"
    assert main(["train", "features", "--suite", "diagnose-v2", "--split", "quick", "--out", str(model)]) == 0
    assert "pump-env evaluate features=" in capsys.readouterr().out
    m = load_model(model)
    assert m["coef"].shape == (11, 2) and m["suite"] == "diagnose-v2"
    with zipfile.ZipFile(model) as z:  # written LZMA-compressed, so a committed model stays small
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_LZMA}
    for suite in ("detect-v2", "diagnose-v2"):
        result = evaluate(f"features={model}", suite, "quick", progress=False)
        assert result["episodes"] == 16
    evil = tmp_path / "evil.skops"
    sio.dump({"detect": np.zeros(1), "diagnose": np.zeros(1), "coef": np.zeros(1), "f": np.linalg.norm}, evil)
    with pytest.raises(ValueError, match="outside the allowed list"):
        load_model(evil)
    with pytest.raises(ValueError, match="not a skops file"):
        load_model(_garbage(tmp_path))

    ppo = tmp_path / "pf.zip"
    assert main(["train", "ppo", "--suite", "detect-v2", "--split", "quick", "--timesteps", "512",
                 "--features", str(model), "--out", str(ppo)]) == 0
    side = tmp_path / "pf.zip.features.npz"
    assert side.exists() and set(np.load(side)) == {"coef", "mean", "std", "features_model", "features_sha256"}
    result = evaluate(f"ppo={ppo}", "detect-v2", "quick", progress=False)
    assert 0.0 <= result["metrics"]["event_detection_rate"] <= 1.0
    from agents.rl import PpoAgent

    first = PpoAgent("PumpHealth/Detect-v3", str(ppo)).policy.mlp_extractor.policy_net[0]
    assert first.in_features == 35 + 2 + 1  # features, the detect classifier's two probabilities, the alarm
    _false_alarm_cost_is_taken_from_raises_with_no_fault(model)
    model.write_bytes(model.read_bytes() + b"\0")  # another features model under the same name
    with pytest.raises(ValueError, match="trained with another 'f.skops'"):
        PpoAgent("PumpHealth/Detect-v3", str(ppo))
    model.unlink()
    with pytest.raises(ValueError, match="needs its features model 'f.skops' beside it"):
        PpoAgent("PumpHealth/Detect-v3", str(ppo))


def _garbage(folder):
    path = folder / "garbage.skops"
    path.write_bytes(b"not a zip")
    return path


def _false_alarm_cost_is_taken_from_raises_with_no_fault(features_model):
    """Training-only shaping of PPO Detect on features: each raise (not a held alarm) while
    no fault is present costs ``false_alarm_cost`` more than the env's own reward."""
    import numpy as np

    from agents.features import load_model
    from agents.rl import feature_env
    from pump_env.benchmark.suites import suite as get_suite
    from pump_env.sb3 import PumpVecEnv

    kwargs = get_suite("detect-v2").split("quick").env_kwargs()
    fm = load_model(features_model)
    actions = ([1, 1], [1, 0], [0, 1], [1, 1])  # raise, hold / lower, lower / raise, raise / hold
    raised = ([True, True], [False, False], [False, True], [True, False])

    def run(cost):
        venv = feature_env(PumpVecEnv("PumpHealth/Detect-v3", num_envs=2, seed=3, **kwargs), np.asarray(fm["coef"]),
                           fm["detect"], running=False, alarm=True, warmup=4, false_alarm_cost=cost)
        venv.reset()
        out = []
        for a in actions:
            venv.step_async(np.array(a))
            _, reward, _, infos = venv.step_wait()
            out.append((reward, np.array([info["fault_class"] for info in infos])))
        return out

    for (plain, classes), (shaped, _), up in zip(run(0.0), run(3.0), raised):
        np.testing.assert_allclose(shaped, plain - 3.0 * (np.array(up) & (classes == 0)))


def test_a_diagnose_policy_of_the_piston_fidelity_classes_loads(tmp_path):
    """A Diagnose policy with the one-piston class (7 actions) loads; a head of any other
    size is refused."""
    import io
    import zipfile

    import gymnasium as gym
    import numpy as np
    import pytest
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy

    from agents.rl import load_policy

    def saved(n_actions, name):
        policy = ActorCriticPolicy(gym.spaces.Box(-np.inf, np.inf, (12,), np.float32),
                                   gym.spaces.Discrete(n_actions), lr_schedule=lambda _: 0.0)
        buf = io.BytesIO()
        torch.save(policy.state_dict(), buf)
        path = tmp_path / name
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr("policy.pth", buf.getvalue())
        return path

    assert load_policy(saved(7, "seven.zip"), "PumpHealth/Diagnose-v3").action_space.n == 7
    assert load_policy(saved(6, "six.zip"), "PumpHealth/Diagnose-v3").action_space.n == 6
    with pytest.raises(ValueError, match="does not fit the MlpPolicy of PumpHealth/Detect-v3"):
        load_policy(saved(7, "seven.zip"), "PumpHealth/Detect-v3")
