"""PPO on features with ``--evidence``: the classifier's log-odds and run lengths in the
observation, and Diagnose as a stopping rule (wait, or declare the leading fault)."""

import numpy as np
import pytest

from pump_env.cli import main


def test_the_evidence_columns_are_the_log_odds_and_the_runs_a_rule_would_count():
    from agents.rl import LOG_ODDS_CLIP, RUN_CAP, Evidence

    ev = Evidence([0, 1, 2, 5])  # healthy, jamming, erosion, sensor (no class 3 or 4 in this model)
    p = np.array([[0.90, 0.05, 0.03, 0.02],   # healthy leads
                  [0.20, 0.10, 0.60, 0.10]])  # erosion leads
    first = np.array([True, True])
    cols = ev.update(p, first)
    np.testing.assert_allclose(cols[:, 0], np.log([0.10 / 0.90, 0.80 / 0.20]) / LOG_ODDS_CLIP)
    np.testing.assert_allclose(cols[:, 1:], [[0, 0], [1 / RUN_CAP, 1 / RUN_CAP]])
    np.testing.assert_array_equal(ev.leader, [1, 2])
    # the next step: sub-env 0 now leans to a fault (sensor leads, not ahead of healthy alone);
    # sub-env 1 keeps erosion ahead, so both its runs grow
    p2 = np.array([[0.45, 0.10, 0.05, 0.40], [0.10, 0.05, 0.80, 0.05]])
    cols = ev.update(p2, np.array([False, False]))
    np.testing.assert_allclose(cols[:, 1:], [[1 / RUN_CAP, 0], [2 / RUN_CAP, 2 / RUN_CAP]])
    np.testing.assert_array_equal(ev.leader, [5, 2])
    # the lead changes hands (erosion -> jamming): the fault run goes on, the class run restarts
    p3 = np.array([[0.45, 0.10, 0.05, 0.40], [0.10, 0.80, 0.05, 0.05]])
    saved = ev.snapshot()
    cols = ev.update(p3, np.array([False, False]))
    np.testing.assert_allclose(cols[1, 1:], [3 / RUN_CAP, 1 / RUN_CAP])
    # a declaration names the leading fault, whatever healthy's probability (the policy judges that)
    np.testing.assert_array_equal(ev.declarations(np.array([1, 1])), [5, 1])
    np.testing.assert_array_equal(ev.declarations(np.array([0, 1])), [0, 1])
    ev.restore(saved)  # a look-ahead leaves no trace
    np.testing.assert_array_equal(ev.leader, [5, 2])
    # a new episode restarts the runs; certainty is clipped, never infinite
    cols = ev.update(np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]), np.array([True, True]))
    np.testing.assert_allclose(cols, [[1.0, 1 / RUN_CAP, 1 / RUN_CAP], [-1.0, 0.0, 0.0]])
    for _ in range(RUN_CAP + 5):
        cols = ev.update(np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]), np.array([False, False]))
    np.testing.assert_allclose(cols[0, 1:], [1.0, 1.0])


@pytest.mark.slow
def test_a_stopping_diagnose_policy_trains_declares_only_the_leading_fault_and_scores(tmp_path, capsys):
    from agents.features import load_model
    from agents.rl import Evidence, PpoAgent, feature_env
    from agents.tree_kernel import CompiledClassifier
    from pump_env.benchmark.runner import evaluate
    from pump_env.benchmark.suites import suite as get_suite
    from pump_env.sb3 import PumpVecEnv

    features = tmp_path / "f.skops"
    assert main(["train", "features", "--suite", "diagnose-v2", "--split", "quick", "--out", str(features)]) == 0
    ppo = tmp_path / "stop.zip"
    assert main(["train", "ppo", "--suite", "diagnose-v2", "--split", "quick", "--timesteps", "512",
                 "--features", str(features), "--evidence", "--num-envs", "4", "--n-steps", "32",
                 "--batch-size", "64", "--n-epochs", "2", "--out", str(ppo)]) == 0
    side = np.load(tmp_path / "stop.zip.features.npz")
    assert int(side["evidence"]) == 1
    agent = PpoAgent("PumpHealth/Diagnose-v3", str(ppo))
    assert isinstance(agent.clf, CompiledClassifier) and isinstance(agent.evidence, Evidence)
    assert agent.policy.action_net.out_features == 2  # wait or declare
    assert agent.policy.mlp_extractor.policy_net[0].in_features == 35 + len(agent.clf.classes_) + Evidence.width

    # the wrapped training env: two actions, a declaration sends the leading fault to the env
    fm = load_model(features)
    kwargs = get_suite("diagnose-v2").split("quick").env_kwargs()
    venv = feature_env(PumpVecEnv("PumpHealth/Diagnose-v3", num_envs=3, seed=1, **kwargs), np.asarray(fm["coef"]),
                       CompiledClassifier(fm["diagnose"]), running=True, alarm=False, warmup=4, evidence=True)
    assert venv.action_space.n == 2
    sent = []
    inner_step = venv.venv.step_async
    venv.venv.step_async = lambda a: (sent.append(np.array(a)), inner_step(a))
    obs = venv.reset()
    classes = np.asarray(fm["diagnose"].classes_)
    p = obs[:, 35:35 + classes.size]  # the class probabilities the policy saw; the leader is their top fault
    np.testing.assert_array_equal(venv.evidence.leader, classes[classes > 0][p[:, classes > 0].argmax(axis=1)])
    venv.evidence.leader, venv.evidence.led = np.array([1, 2, 5]), np.array([3.0, 1.0, 0.0])  # as if observed
    venv.step_async(np.array([1, 0, 1]))  # declare, wait, declare
    venv.step_wait()
    np.testing.assert_array_equal(sent[-1], [1, 0, 5])

    result = evaluate(f"ppo={ppo}", "diagnose-v2", "quick", progress=False)
    assert result["episodes"] == 16 and 0.0 <= result["metrics"]["balanced_accuracy"] <= 1.0
    from types import SimpleNamespace

    from agents.rl import train_command

    base = dict(suite="diagnose-v3", split="quick", timesteps=16, seed=0, out="x.zip", false_alarm_cost=0.0)
    with pytest.raises(ValueError, match="--evidence is the features classifier's"):
        train_command(SimpleNamespace(features=None, evidence=True, **base))
    with pytest.raises(ValueError, match=r"--gamma 1.0: allowed \[0.9, 1\)"):
        train_command(SimpleNamespace(features=str(features), evidence=True, gamma=1.0, **base))


def test_the_policys_classifier_runs_compiled_with_scikit_learns_probabilities():
    from sklearn.ensemble import HistGradientBoostingClassifier

    from agents.features import SeedEnsemble
    from agents.rl import fast_classifier
    from agents.tree_kernel import CompiledClassifier

    rng = np.random.default_rng(4)
    x = rng.normal(size=(1500, 6))
    y = (x[:, 1] + 0.3 * rng.normal(size=1500) > 0.5).astype(int)
    ensemble = SeedEnsemble([HistGradientBoostingClassifier(max_iter=20, random_state=s).fit(x, y) for s in (0, 1)])
    fast = fast_classifier(ensemble)
    assert isinstance(fast, SeedEnsemble) and all(isinstance(m, CompiledClassifier) for m in fast.members)
    new = rng.normal(size=(50, 6))
    assert np.allclose(fast.predict_proba(new), ensemble.predict_proba(new), rtol=0, atol=1e-12)
    assert fast_classifier(fast.members[0]) is fast.members[0]  # anything else passes through


def test_a_ppo_recipe_is_checked_before_anything_runs():
    from agents.rl import ppo_recipe

    assert ppo_recipe() == {"num_envs": 8, "n_steps": 256, "batch_size": 256, "n_epochs": 10}  # the trainer's
    assert ppo_recipe(64, 64, 4096, 5)["n_steps"] == 64
    for bad, match in ((dict(num_envs=0), r"--num-envs 0: allowed 1 .. 256"),
                       (dict(num_envs=8, n_steps=16, batch_size=200), r"--batch-size 200: allowed 2 .. 128"),
                       (dict(n_steps=1), r"--n-steps 1: allowed 2 .. 8192"),
                       (dict(n_epochs=0), r"--n-epochs 0: allowed 1 .. 100")):
        with pytest.raises(ValueError, match=match):
            ppo_recipe(**bad)
